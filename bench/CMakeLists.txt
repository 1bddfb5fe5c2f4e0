add_executable(bench_intra bench_intra.c)
target_link_libraries(bench_intra PRIVATE tubenet_lib)
