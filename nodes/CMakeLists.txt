# Domain types and nodes. Each domain folder is globbed, so adding a node is adding one file pair.
# VTK stays private: only the io/ sources include its headers.
find_package(VTK REQUIRED COMPONENTS IOImage IOXML IOLegacy CommonDataModel CommonCore metaio expat)
find_package(ZLIB REQUIRED)
file(GLOB MF_NODE_SOURCES CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/*/*.cpp)
add_library(mf_nodes SHARED ${MF_NODE_SOURCES})
target_link_libraries(mf_nodes PUBLIC mf_framework Eigen3::Eigen PRIVATE ${VTK_LIBRARIES} ZLIB::ZLIB)

# The demo graph is compiled in, so `morphflow demo` works from any folder.
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/graphs/demo.yaml)
file(READ ${PROJECT_SOURCE_DIR}/graphs/demo.yaml DEMO_YAML)
string(REGEX MATCH "fixed:[^\n]*default: inputs/fixed([.a-z]+)" _ ${DEMO_YAML})
set(DEMO_EXT ${CMAKE_MATCH_1})
configure_file(demo/demo_graph.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/nodes/demo/demo_graph.h @ONLY)
target_include_directories(mf_nodes PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/generated)
