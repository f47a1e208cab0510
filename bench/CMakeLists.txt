# Benchmarks: built with the project, run by hand; figures go to bench/RESULTS.md.
add_executable(bench_framework framework_bench.cpp)
target_link_libraries(bench_framework PRIVATE mf_nodes mf_framework)
add_subdirectory(denoise)
