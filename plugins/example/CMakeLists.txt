# An out-of-tree node library: built separately from the nodes, loaded with --plugin or MORPHFLOW_PLUGIN_PATH.
add_library(morphflow_example MODULE threshold.cpp)
target_link_libraries(morphflow_example PRIVATE mf_nodes)
set_target_properties(morphflow_example PROPERTIES PREFIX "" OUTPUT_NAME morphflow_example)
