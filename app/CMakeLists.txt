# Scene I/O, rendering, the solve and graph commands (a library, so tests and the fuzzer link it), and the executable.
add_library(kcontact_app
  src/scene.cpp
  src/render.cpp
  src/system_io.cpp
  src/solve_command.cpp
  src/graph_io.cpp
  src/graph_command.cpp)
add_library(kcontact::app ALIAS kcontact_app)
target_include_directories(kcontact_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(kcontact_app PUBLIC kcontact::graph kcontact::bezier kcontact::solver
                      PRIVATE nlohmann_json::nlohmann_json)
kcontact_precompile(kcontact_app <algorithm> <cmath> <string> <utility> <vector> <nlohmann/json.hpp> <kcontact/app/scene.hpp> <kcontact/graph/rigid_graph.hpp>)

if(KCONTACT_BUILD_APP AND NOT KCONTACT_FUZZ)
  add_executable(kcontact src/main.cpp)
  target_link_libraries(kcontact PRIVATE kcontact::app CLI11::CLI11 nlohmann_json::nlohmann_json)
endif()
