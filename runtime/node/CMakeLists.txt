# Inputs without DDS: rosbag2 (MCAP) replay and the vision_msgs detection
# choice, for the CLI's replay, which should not load Fast DDS to read a bag.
add_library(confgate_node_inputs STATIC src/vision_input.cpp src/bag_input.cpp)
set_target_properties(confgate_node_inputs PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(confgate_node_inputs PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(confgate_node_inputs PUBLIC confgate_io confgate_msgs_types confgate_ros)
confgate_set_warnings(confgate_node_inputs)

# A composed process: camera (detections out), gate (commands and status out),
# consumer (commands in), over the DDS transport.
add_library(confgate_node STATIC src/node.cpp src/node_config.cpp src/camera_stage.cpp src/gate_stage.cpp
  src/consumer_stage.cpp
  src/recorder.cpp)
set_target_properties(confgate_node PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(confgate_node PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(confgate_node PUBLIC confgate_node_inputs confgate_io confgate_dds PRIVATE confgate_yaml_support nlohmann_json::nlohmann_json Threads::Threads)
confgate_set_warnings(confgate_node)
