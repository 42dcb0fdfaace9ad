add_executable(kernel_bench bench_subdivide.cpp)
target_link_libraries(kernel_bench PRIVATE kcontact::bezier benchmark::benchmark)
add_executable(solver_bench bench_solver.cpp)
target_link_libraries(solver_bench PRIVATE kcontact::solver benchmark::benchmark)
add_executable(curve_bench bench_curve.cpp)
target_link_libraries(curve_bench PRIVATE kcontact::solver benchmark::benchmark)
target_include_directories(curve_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests)  # curve_fixtures.hpp
