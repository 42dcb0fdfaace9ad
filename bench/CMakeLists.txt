add_executable(kernel_bench bench_subdivide.cpp)
target_link_libraries(kernel_bench PRIVATE kcontact::bezier benchmark::benchmark)
