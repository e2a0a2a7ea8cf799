# The DDS transport: participant, QoS, typed endpoints over the generated types.
add_library(confgate_dds STATIC src/participant.cpp src/endpoints.cpp src/diagnostics.cpp src/ros_graph.cpp src/xcdr2_reader.cpp src/xcdr2_writer.cpp src/impaired_transport.cpp src/security.cpp src/keystore.cpp)
set_target_properties(confgate_dds PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(confgate_dds PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(confgate_dds PUBLIC confgate_msgs confgate_msgs_cyclone confgate_ros fastrtps)
confgate_set_warnings(confgate_dds)
