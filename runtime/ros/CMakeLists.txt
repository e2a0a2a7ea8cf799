# ROS 2 conventions without ROS 2: .msg definitions (embedded), XCDR2 payloads
# read by XCDR1 types, and the ROS graph's discovery message.
set(definitions_cpp ${CMAKE_CURRENT_BINARY_DIR}/builtin_definitions.cpp)
set(CONFGATE_EMBEDDED_MSGS
  builtin_interfaces/msg/Time
  std_msgs/msg/Header
  confgate_msgs/msg/Detection
  confgate_msgs/msg/HeadingCommand
  confgate_msgs/msg/GateStatus
  ${CONFGATE_MSG_FILES})
set(msg_roots ${PROJECT_SOURCE_DIR}/idl ${PROJECT_SOURCE_DIR}/examples/ros2)
set(msg_sources)
foreach(name ${CONFGATE_EMBEDDED_MSGS})
  foreach(root ${msg_roots})
    if(EXISTS ${root}/${name}.msg)
      list(APPEND msg_sources ${root}/${name}.msg)
    endif()
  endforeach()
endforeach()
string(REPLACE ";" "|" roots_arg "${msg_roots}")
string(REPLACE ";" "|" names_arg "${CONFGATE_EMBEDDED_MSGS}")
add_custom_command(
  OUTPUT ${definitions_cpp}
  COMMAND ${CMAKE_COMMAND} -DOUT=${definitions_cpp} -DROOTS=${roots_arg} -DNAMES=${names_arg}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_definitions.cmake
  DEPENDS ${msg_sources} ${CMAKE_CURRENT_SOURCE_DIR}/embed_definitions.cmake
  COMMENT "Embedding the .msg definitions"
  VERBATIM)
add_library(confgate_ros STATIC src/message_definition.cpp src/xcdr.cpp ${definitions_cpp})
set_target_properties(confgate_ros PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(confgate_ros PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(confgate_ros PUBLIC fastcdr)  # cdr_decode.hpp
confgate_set_warnings(confgate_ros)
