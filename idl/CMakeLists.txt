# Generates the DDS types with fastddsgen at build time, into the build tree
# (never into the source tree), one folder per ROS 2 package so the
# generated includes ("std_msgs/msg/Header.h") resolve.
find_program(FASTDDSGEN fastddsgen REQUIRED)
set(CONFGATE_IDL_GEN ${CMAKE_CURRENT_BINARY_DIR}/gen)
set(CONFGATE_IDL_FILES
  builtin_interfaces/msg/Time
  std_msgs/msg/Header
  confgate_msgs/msg/Detection
  confgate_msgs/msg/HeadingCommand
  confgate_msgs/msg/GateStatus)
# ROS 2 packages confgate reads but does not own: their .msg sources are here,
# converted to IDL (idl/msg_to_idl.py, rosidl's layout) into the build tree.
set(CONFGATE_MSG_FILES
  geometry_msgs/msg/Point
  geometry_msgs/msg/Quaternion
  geometry_msgs/msg/Pose
  geometry_msgs/msg/PoseWithCovariance
  vision_msgs/msg/Point2D
  vision_msgs/msg/Pose2D
  vision_msgs/msg/BoundingBox2D
  vision_msgs/msg/ObjectHypothesis
  vision_msgs/msg/ObjectHypothesisWithPose
  vision_msgs/msg/Detection2D
  vision_msgs/msg/Detection2DArray)
set(CONFGATE_MSG_IDL_DIR ${CMAKE_CURRENT_BINARY_DIR}/from_msg)
find_program(CONFGATE_IDL_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH REQUIRED)
set(msg_idls)
foreach(msg ${CONFGATE_MSG_FILES})
  add_custom_command(
    OUTPUT ${CONFGATE_MSG_IDL_DIR}/${msg}.idl
    COMMAND ${CONFGATE_IDL_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/msg_to_idl.py ${CMAKE_CURRENT_SOURCE_DIR}/${msg}.msg
            ${CONFGATE_MSG_IDL_DIR}/${msg}.idl
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${msg}.msg ${CMAKE_CURRENT_SOURCE_DIR}/msg_to_idl.py
    COMMENT "msg_to_idl ${msg}.msg"
    VERBATIM)
  list(APPEND msg_idls ${CONFGATE_MSG_IDL_DIR}/${msg}.idl)
endforeach()
set(CONFGATE_MSG_FILES ${CONFGATE_MSG_FILES} PARENT_SCOPE)
set(CONFGATE_MSG_IDLS ${msg_idls} PARENT_SCOPE)
set(CONFGATE_MSG_IDL_DIR ${CONFGATE_MSG_IDL_DIR} PARENT_SCOPE)

set(generated_sources)
foreach(idl ${CONFGATE_IDL_FILES} ${CONFGATE_MSG_FILES})
  get_filename_component(dir ${idl} DIRECTORY)
  get_filename_component(name ${idl} NAME)
  set(out ${CONFGATE_IDL_GEN}/${dir})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${idl}.idl)
    set(source ${CMAKE_CURRENT_SOURCE_DIR}/${idl}.idl)
  else()
    set(source ${CONFGATE_MSG_IDL_DIR}/${idl}.idl)
  endif()
  set(files ${out}/${name}.cxx ${out}/${name}.h ${out}/${name}PubSubTypes.cxx ${out}/${name}PubSubTypes.h)
  add_custom_command(
    OUTPUT ${files}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${out}
    # -typeros2: ROS 2 type names (pkg::msg::dds_::Type_); -cs: case sensitive;
    # no -typeobject, which ROS-facing types must not carry.
    COMMAND ${FASTDDSGEN} -typeros2 -cs -replace -d ${out} -I ${CMAKE_CURRENT_SOURCE_DIR} -I ${CONFGATE_MSG_IDL_DIR}
            ${source}
    DEPENDS ${source} ${msg_idls}
    COMMENT "fastddsgen ${idl}.idl"
    VERBATIM)
  list(APPEND generated_sources ${out}/${name}.cxx ${out}/${name}PubSubTypes.cxx)
endforeach()

add_library(confgate_msgs STATIC ${generated_sources})
set_target_properties(confgate_msgs PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(confgate_msgs SYSTEM PUBLIC ${CONFGATE_IDL_GEN})
target_link_libraries(confgate_msgs PUBLIC fastrtps fastcdr)
