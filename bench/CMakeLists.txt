# Benchmarks: built with the project, run by hand; figures go to bench/RESULTS.md.
add_executable(bench_framework framework_bench.cpp)
target_link_libraries(bench_framework PRIVATE mf_nodes mf_framework)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/denoise/CMakeLists.txt)
  add_subdirectory(denoise)
endif()
