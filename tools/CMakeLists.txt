add_executable(morphflow morphflow.cpp)
target_link_libraries(morphflow PRIVATE mf_nodes mf_framework CLI11::CLI11)
