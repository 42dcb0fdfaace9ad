add_library(kcontact_solver src/zero_dim_solver.cpp src/curve_solver.cpp)
add_library(kcontact::solver ALIAS kcontact_solver)
target_include_directories(kcontact_solver PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(kcontact_solver PUBLIC kcontact::bezier PRIVATE Eigen3::Eigen)
