# The denoising benchmark (issue 4): thesis chapter 3 protocol on colin27. Figures go to bench/RESULTS.md.
add_executable(bench_denoise denoise_bench.cpp protocol.cpp)
target_link_libraries(bench_denoise PRIVATE mf_nodes mf_framework)
target_compile_definitions(bench_denoise PRIVATE MF_SHARED_DATA="${PROJECT_SOURCE_DIR}/../shared/data")

# The ITK reference (CurvatureAnisotropicDiffusionImageFilter): an optional, separate target that is never
# part of the default build or CI. Configure with -DMORPHFLOW_BENCH_ITK=ON (needs Debian's
# libinsighttoolkit5-dev), then build it by name: ninja bench_denoise_itk. Skipped when ITK is absent.
option(MORPHFLOW_BENCH_ITK "configure the ITK reference of the denoising benchmark" OFF)
if(MORPHFLOW_BENCH_ITK)
  enable_language(C)  # ITK's exported configuration probes HDF5 with a C compiler
  find_package(ITK QUIET COMPONENTS ITKCommon ITKAnisotropicSmoothing)
  if(ITK_FOUND)
    include(${ITK_USE_FILE})
    add_executable(bench_denoise_itk EXCLUDE_FROM_ALL itk_curvature_bench.cpp protocol.cpp)
    target_link_libraries(bench_denoise_itk PRIVATE mf_nodes mf_framework ${ITK_LIBRARIES})
    target_compile_definitions(bench_denoise_itk PRIVATE MF_SHARED_DATA="${PROJECT_SOURCE_DIR}/../shared/data")
  else()
    message(STATUS "ITK not found: bench_denoise_itk is skipped")
  endif()
endif()
