add_executable(bench_intra bench_intra.c)
target_link_libraries(bench_intra PRIVATE tubenet_lib)
target_include_directories(bench_intra PRIVATE ${CMAKE_SOURCE_DIR}/src)
