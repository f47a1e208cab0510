# libFuzzer targets, one per input surface (docs/fuzzing.md); configured with MORPHFLOW_FUZZ=ON, clang.
add_library(mf_fuzz_support STATIC fuzz_support.cpp)
target_link_libraries(mf_fuzz_support PUBLIC mf_nodes mf_framework)

# A target, and a test that replays its seeds (tests/fuzz/corpus/<name without fuzz_>) under this build's
# sanitizers; given files, not a folder, libFuzzer writes nothing.
function(mf_fuzz_target name source)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE mf_fuzz_support)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  string(REPLACE "fuzz_" "" corpus ${name})
  file(GLOB seeds CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${corpus}/*)
  add_test(NAME ${name}_seeds COMMAND ${name} ${seeds})
  set_tests_properties(${name}_seeds PROPERTIES
    ENVIRONMENT "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp")
endfunction()

mf_fuzz_target(fuzz_graph fuzz_graph.cpp)
mf_fuzz_target(fuzz_mfv fuzz_mfv.cpp)

# A reader target: name, value type, file names (the reader gets the first; see fuzz_reader.cpp).
function(mf_fuzz_reader name type files)
  mf_fuzz_target(${name} fuzz_reader.cpp)
  target_compile_definitions(${name} PRIVATE MF_FUZZ_TYPE="${type}" MF_FUZZ_FILES="${files}")
endfunction()

mf_fuzz_reader(fuzz_nifti image input.nii)
mf_fuzz_reader(fuzz_nifti_gz image input.nii.gz)
mf_fuzz_reader(fuzz_mha image input.mha)
mf_fuzz_reader(fuzz_mhd image "input.mhd,input.raw")
mf_fuzz_reader(fuzz_vtu mesh input.vtu)
mf_fuzz_reader(fuzz_legacy_vtk mesh input.vtk)
mf_fuzz_reader(fuzz_ansys mesh "input.node,input.elem")
mf_fuzz_reader(fuzz_abaqus mesh input.inp)
mf_fuzz_reader(fuzz_febio mesh input.feb)
mf_fuzz_reader(fuzz_elastix transform "input.txt,input.0.txt")
mf_fuzz_reader(fuzz_vtp surface input.vtp)
mf_fuzz_reader(fuzz_stl surface input.stl)
