# One Catch2 executable per source folder; each test file mirrors one unit.
function(mf_test_dir name dir)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*.cpp)
  if(NOT sources)
    return()
  endif()
  add_executable(${name} ${sources})
  target_link_libraries(${name} PRIVATE Catch2::Catch2WithMain ${ARGN})
  target_compile_definitions(${name} PRIVATE
    MF_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    MF_BINARY_DIR="${PROJECT_BINARY_DIR}"
    MF_SHARED_DATA="${PROJECT_SOURCE_DIR}/../shared/data")
  add_test(NAME ${name} COMMAND ${name} --order rand --rng-seed 7)
endfunction()

add_library(mf_wrong_abi_plugin MODULE fixtures/wrong_abi_plugin.cpp)
target_link_libraries(mf_wrong_abi_plugin PRIVATE mf_framework)
set_target_properties(mf_wrong_abi_plugin PROPERTIES PREFIX "")

mf_test_dir(test_framework framework mf_nodes mf_framework)
mf_test_dir(test_nodes_image nodes/image mf_nodes)
mf_test_dir(test_nodes_types nodes/types mf_nodes)
if(TARGET test_framework)
  add_dependencies(test_framework morphflow morphflow_example mf_wrong_abi_plugin)
  target_compile_definitions(test_framework PRIVATE
    MF_MORPHFLOW_EXE="$<TARGET_FILE:morphflow>"
    MF_EXAMPLE_PLUGIN="$<TARGET_FILE:morphflow_example>"
    MF_WRONG_ABI_PLUGIN="$<TARGET_FILE:mf_wrong_abi_plugin>")
endif()
# The cohort tests drive the morphflow executable (local workers are child processes).
mf_test_dir(test_cohort cohort mf_nodes mf_framework)
if(TARGET test_cohort)
  add_dependencies(test_cohort morphflow)
  target_compile_definitions(test_cohort PRIVATE MF_MORPHFLOW_EXE="$<TARGET_FILE:morphflow>")
endif()
# The HTML report with the built-in previewers (tools/previews.cpp); zlib only to decode PNGs in checks.
find_package(ZLIB REQUIRED)
mf_test_dir(test_tools tools mf_previews ZLIB::ZLIB)
if(TARGET test_tools)
  add_dependencies(test_tools morphflow)
  target_compile_definitions(test_tools PRIVATE MF_MORPHFLOW_EXE="$<TARGET_FILE:morphflow>")
endif()
# TBB: the determinism test sets the thread count itself (the framework keeps TBB private).
mf_test_dir(test_denoise denoise mf_nodes TBB::tbb)
mf_test_dir(test_io io mf_nodes ZLIB::ZLIB)
mf_test_dir(test_transform transform mf_nodes)
mf_test_dir(test_register register mf_nodes)
mf_test_dir(test_mesh mesh mf_nodes)
# The cross-check against VTK's vtkMeshQuality: VTK stays out of nodes/mesh, only this test links it.
find_package(VTK REQUIRED COMPONENTS FiltersVerdict CommonDataModel CommonCore)
mf_test_dir(test_mesh_vtk mesh/vtk mf_nodes VTK::FiltersVerdict VTK::CommonDataModel VTK::CommonCore)
# The layering check of nodes/CMakeLists.txt refuses an include of an undeclared domain (on generated files).
add_test(NAME "the layering check refuses a header of an undeclared domain and names the fix"
         COMMAND ${CMAKE_COMMAND} -DCHECK=${PROJECT_SOURCE_DIR}/nodes/check_layering.cmake
                 -DWORK=${CMAKE_CURRENT_BINARY_DIR}/layering_check -P ${CMAKE_CURRENT_SOURCE_DIR}/nodes/layering_check.cmake)
if(MORPHFLOW_FUZZ)
  add_subdirectory(fuzz)
endif()
