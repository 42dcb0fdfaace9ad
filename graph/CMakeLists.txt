# The motion graph (DESIGN.md section 5): the rigid 2-contact graph.
add_library(kcontact_graph src/rigid_graph.cpp src/diagonal_band.cpp src/band_chain.cpp src/band_sweep.cpp src/edge_certify.cpp)
add_library(kcontact::graph ALIAS kcontact_graph)
target_include_directories(kcontact_graph PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
find_package(Threads REQUIRED)
target_link_libraries(kcontact_graph PUBLIC kcontact::contact kcontact::solver kcontact::bezier PRIVATE Threads::Threads Eigen3::Eigen)
kcontact_precompile(kcontact_graph <algorithm> <cmath> <string> <utility> <vector> <Eigen/Dense> <kcontact/graph/rigid_graph.hpp> <kcontact/graph/band_chain.hpp>)
