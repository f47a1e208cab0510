# Domain types and nodes: one object library per folder nodes/<domain>/ (its *.cpp globbed, so adding a
# node is adding one file pair), linked into the one shared library mf_nodes that tools, tests and plugins
# use (one copy of every registered type, so plugins and the host agree on it).
#
# mf_domain(<domain> [DEPS <domain>...] [PRIVATE <library>...]) declares a domain and the domains its code
# may include. Every header is found from the project root, so include paths cannot enforce that; instead
# check_layering.cmake runs before the domain compiles and fails the build when a file includes a header of
# an undeclared domain (or climbs out with ".."), naming the file, the line and the fix.
find_package(VTK REQUIRED COMPONENTS IOImage IOXML IOLegacy FiltersCore CommonDataModel CommonCore metaio expat)
find_package(ZLIB REQUIRED)

set(MF_DOMAINS "")
macro(mf_domain name)
  cmake_parse_arguments(_mf "" "" "DEPS;PRIVATE" ${ARGN})
  file(GLOB _mf_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${name}/*.cpp)
  file(GLOB _mf_headers CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${name}/*.h)
  add_library(mf_${name} OBJECT ${_mf_sources})
  target_link_libraries(mf_${name} PUBLIC mf_framework Eigen3::Eigen PRIVATE ${_mf_PRIVATE})
  foreach(_mf_dep IN LISTS _mf_DEPS)
    target_link_libraries(mf_${name} PUBLIC mf_${_mf_dep})
  endforeach()
  set(_mf_stamp ${CMAKE_CURRENT_BINARY_DIR}/layering/${name}.ok)
  string(REPLACE ";" "," _mf_allowed "${_mf_DEPS}")
  string(REPLACE ";" "," _mf_files "${_mf_sources};${_mf_headers}")
  add_custom_command(OUTPUT ${_mf_stamp}
    COMMAND ${CMAKE_COMMAND} -DDOMAIN=${name} "-DALLOWED=${_mf_allowed}" "-DFILES=${_mf_files}"
            -DROOT=${PROJECT_SOURCE_DIR} -DSTAMP=${_mf_stamp} -P ${CMAKE_CURRENT_SOURCE_DIR}/check_layering.cmake
    DEPENDS ${_mf_sources} ${_mf_headers} ${CMAKE_CURRENT_SOURCE_DIR}/check_layering.cmake
    COMMENT "Checking the includes of nodes/${name}" VERBATIM)
  add_custom_target(mf_${name}_layering DEPENDS ${_mf_stamp})
  add_dependencies(mf_${name} mf_${name}_layering)
  list(APPEND MF_DOMAINS ${name})
endmacro()

mf_domain(types)
mf_domain(image   DEPS types PRIVATE VTK::FiltersCore VTK::CommonDataModel VTK::CommonCore)
mf_domain(filter  DEPS types)
mf_domain(mesh    DEPS types)
mf_domain(eval    DEPS types image)
mf_domain(io      DEPS types mesh PRIVATE ${VTK_LIBRARIES} ZLIB::ZLIB)
mf_domain(denoise DEPS types image filter)
mf_domain(demo    DEPS types)
mf_domain(transform DEPS types)
mf_domain(register  DEPS types image io)

# The umbrella: every domain's objects plus register_all.cpp, the one file that sees every domain.
add_library(mf_nodes SHARED register_all.cpp)
target_link_libraries(mf_nodes PUBLIC mf_framework Eigen3::Eigen)
foreach(domain IN LISTS MF_DOMAINS)
  target_link_libraries(mf_nodes PRIVATE mf_${domain})
endforeach()

# The demo graph and the routine it runs are compiled in, so `morphflow demo` works from any folder.
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
             ${PROJECT_SOURCE_DIR}/graphs/demo.yaml ${PROJECT_SOURCE_DIR}/graphs/synthetic_level1.yaml)
file(READ ${PROJECT_SOURCE_DIR}/graphs/demo.yaml DEMO_YAML)
file(READ ${PROJECT_SOURCE_DIR}/graphs/synthetic_level1.yaml LEVEL1_YAML)
configure_file(demo/demo_graph.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/nodes/demo/demo_graph.h @ONLY)
target_include_directories(mf_demo PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
