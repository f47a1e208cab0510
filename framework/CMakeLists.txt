# The framework knows no medicine: it links TBB, yaml-cpp, xxhash, zstd (and nlohmann-json in report.cpp), all
# privately: no framework header includes them, and nodes reach threads only through parallel_for (context.h).
file(GLOB MF_FRAMEWORK_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(mf_framework SHARED ${MF_FRAMEWORK_SOURCES})
target_include_directories(mf_framework PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mf_framework PRIVATE TBB::tbb yaml-cpp PkgConfig::XXHASH PkgConfig::ZSTD
                      nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS})
target_compile_definitions(mf_framework PUBLIC MORPHFLOW_VERSION="${PROJECT_VERSION}")
