# Domain types and nodes. Each domain folder is globbed, so adding a node is adding one file pair.
# VTK stays private: only the io/ sources include its headers.
find_package(VTK REQUIRED COMPONENTS IOImage IOXML IOLegacy CommonDataModel CommonCore)
find_package(ZLIB REQUIRED)
file(GLOB MF_NODE_SOURCES CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/*/*.cpp)
add_library(mf_nodes STATIC ${MF_NODE_SOURCES})
target_link_libraries(mf_nodes PUBLIC mf_framework Eigen3::Eigen PRIVATE ${VTK_LIBRARIES} ZLIB::ZLIB)
