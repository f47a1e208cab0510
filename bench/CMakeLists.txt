# Benchmarks: built with the project, run by hand; figures go to bench/RESULTS.md.
add_executable(bench_framework framework_bench.cpp)
target_link_libraries(bench_framework PRIVATE mf_nodes mf_framework)
add_subdirectory(denoise)
add_executable(bench_mrf register/mrf_bench.cpp)
target_link_libraries(bench_mrf PRIVATE mf_nodes mf_framework)
add_executable(bench_locator mesh/locator_bench.cpp)
target_link_libraries(bench_locator PRIVATE mf_nodes mf_framework)
