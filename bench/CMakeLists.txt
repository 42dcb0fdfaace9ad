add_executable(kernel_bench bench_subdivide.cpp)
target_link_libraries(kernel_bench PRIVATE kcontact::bezier benchmark::benchmark)
add_executable(solver_bench bench_solver.cpp)
target_link_libraries(solver_bench PRIVATE kcontact::solver benchmark::benchmark)
