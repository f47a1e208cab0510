# Pictures of the built-in types for HTML reports (a library so that tests/tools can reach it).
add_library(mf_previews STATIC previews.cpp)
target_link_libraries(mf_previews PUBLIC mf_nodes mf_framework)
add_executable(morphflow morphflow.cpp huge_pages.cpp)
target_link_libraries(morphflow PRIVATE mf_previews mf_nodes mf_framework CLI11::CLI11)
