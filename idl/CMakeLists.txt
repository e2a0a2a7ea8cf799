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
set(CONFGATE_IDL_FILES ${CONFGATE_IDL_FILES} PARENT_SCOPE)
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

# fastddsgen also generates code for every file an IDL file includes, and it
# preprocesses through fixed names in its temporary directory
# (/tmp/<Name>.idl.cc by default). Runs in parallel over files that include
# one another therefore truncate each other's inputs and rewrite each other's
# outputs (a CI build once read Quaternion.idl as empty). So one command runs
# fastddsgen over the files one after another, with a temporary directory of
# its own, and nothing compiles until all of them are written.
set(fastddsgen_tmp ${CMAKE_CURRENT_BINARY_DIR}/fastddsgen_tmp)
set(generated_types)
set(generated_pubsub_types)
set(generated_files)
set(generate_commands COMMAND ${CMAKE_COMMAND} -E make_directory ${fastddsgen_tmp})
set(generate_depends ${msg_idls})
foreach(idl ${CONFGATE_IDL_FILES} ${CONFGATE_MSG_FILES})
  get_filename_component(dir ${idl} DIRECTORY)
  get_filename_component(name ${idl} NAME)
  set(out ${CONFGATE_IDL_GEN}/${dir})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${idl}.idl)
    set(source ${CMAKE_CURRENT_SOURCE_DIR}/${idl}.idl)
    list(APPEND generate_depends ${source})
  else()
    set(source ${CONFGATE_MSG_IDL_DIR}/${idl}.idl)
  endif()
  # -typeros2: ROS 2 type names (pkg::msg::dds_::Type_); -cs: case sensitive;
  # no -typeobject, which ROS-facing types must not carry.
  list(APPEND generate_commands COMMAND ${CMAKE_COMMAND} -E make_directory ${out}
       COMMAND ${FASTDDSGEN} -typeros2 -cs -replace -t ${fastddsgen_tmp} -d ${out} -I ${CMAKE_CURRENT_SOURCE_DIR}
               -I ${CONFGATE_MSG_IDL_DIR} ${source})
  list(APPEND generated_files ${out}/${name}.cxx ${out}/${name}.h ${out}/${name}PubSubTypes.cxx
       ${out}/${name}PubSubTypes.h)
  list(APPEND generated_types ${out}/${name}.cxx)
  list(APPEND generated_pubsub_types ${out}/${name}PubSubTypes.cxx)
endforeach()
add_custom_command(
  OUTPUT ${generated_files}
  ${generate_commands}
  DEPENDS ${generate_depends}
  COMMENT "fastddsgen: the DDS types"
  VERBATIM)
# The one owner of that command: both libraries below wait for it, so make
# never runs it twice at once.
add_custom_target(confgate_msgs_generate DEPENDS ${generated_files})

# The types alone need only Fast CDR (reading bags: node/bag_input.hpp); their
# TopicDataTypes, Fast DDS too.
add_library(confgate_msgs_types STATIC ${generated_types})
set_target_properties(confgate_msgs_types PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(confgate_msgs_types SYSTEM PUBLIC ${CONFGATE_IDL_GEN})
target_link_libraries(confgate_msgs_types PUBLIC fastcdr)
add_dependencies(confgate_msgs_types confgate_msgs_generate)
add_library(confgate_msgs STATIC ${generated_pubsub_types})
set_target_properties(confgate_msgs PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_link_libraries(confgate_msgs PUBLIC confgate_msgs_types fastrtps)
add_dependencies(confgate_msgs confgate_msgs_generate)

# The same types for Cyclone DDS (compiled by its idlc), with ROS 2's DDS
# type names spelled out (ros_idl.cmake; msg_to_idl.py --dds-names): the
# XCDR2 reader (runtime/dds/xcdr2_reader.hpp) and the tests' Cyclone peers.
find_program(IDLC idlc REQUIRED)
set(ros_idl ${CMAKE_CURRENT_BINARY_DIR}/ros_idl)
set(cyclone_gen ${CMAKE_CURRENT_BINARY_DIR}/cyclone)
set(ros_idl_names ${CONFGATE_IDL_FILES} ${CONFGATE_MSG_FILES})
set(mangled)
set(mangle_commands)
set(mangle_depends ${CMAKE_CURRENT_SOURCE_DIR}/ros_idl.cmake ${CMAKE_CURRENT_SOURCE_DIR}/msg_to_idl.py)
foreach(idl ${CONFGATE_IDL_FILES})
  list(APPEND mangled ${ros_idl}/${idl}.idl)
  list(APPEND mangle_commands COMMAND ${CMAKE_COMMAND} -DIN=${CMAKE_CURRENT_SOURCE_DIR}/${idl}.idl
       -DOUT=${ros_idl}/${idl}.idl -P ${CMAKE_CURRENT_SOURCE_DIR}/ros_idl.cmake)
  list(APPEND mangle_depends ${CMAKE_CURRENT_SOURCE_DIR}/${idl}.idl)
endforeach()
foreach(msg ${CONFGATE_MSG_FILES})
  list(APPEND mangled ${ros_idl}/${msg}.idl)
  list(APPEND mangle_commands COMMAND ${CONFGATE_IDL_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/msg_to_idl.py
       ${CMAKE_CURRENT_SOURCE_DIR}/${msg}.msg ${ros_idl}/${msg}.idl --dds-names)
  list(APPEND mangle_depends ${CMAKE_CURRENT_SOURCE_DIR}/${msg}.msg)
endforeach()
# All rewritten IDL first, in one step: idlc of one file reads the files it includes.
add_custom_command(
  OUTPUT ${mangled}
  ${mangle_commands}
  DEPENDS ${mangle_depends}
  COMMENT "IDL with ROS 2 type names for Cyclone DDS"
  VERBATIM)
set(cyclone_sources)
foreach(idl ${ros_idl_names})
  get_filename_component(dir ${idl} DIRECTORY)
  add_custom_command(
    OUTPUT ${cyclone_gen}/${idl}.c ${cyclone_gen}/${idl}.h
    COMMAND ${CMAKE_COMMAND} -E make_directory ${cyclone_gen}/${dir}
    COMMAND ${IDLC} -I ${ros_idl} -b ${ros_idl} -o ${cyclone_gen} ${ros_idl}/${idl}.idl
    DEPENDS ${mangled}
    COMMENT "idlc ${idl}.idl"
    VERBATIM)
  list(APPEND cyclone_sources ${cyclone_gen}/${idl}.c)
endforeach()
# The same types without @final, as idlc reads them by default (-x
# appendable): what rosidl's IDL is to a vendor that reads it as written.
# The node serves such peers too (xcdr2_reader.hpp, xcdr2_writer.hpp).
set(ros_idl_appendable ${CMAKE_CURRENT_BINARY_DIR}/ros_idl_appendable)
set(cyclone_gen_appendable ${CMAKE_CURRENT_BINARY_DIR}/cyclone_appendable)
set(appendable_idls)
set(appendable_commands)
foreach(idl ${ros_idl_names})
  list(APPEND appendable_idls ${ros_idl_appendable}/${idl}.idl)
  list(APPEND appendable_commands COMMAND ${CMAKE_COMMAND} -DIN=${ros_idl}/${idl}.idl
       -DOUT=${ros_idl_appendable}/${idl}.idl -P ${CMAKE_CURRENT_SOURCE_DIR}/strip_final.cmake)
endforeach()
add_custom_command(
  OUTPUT ${appendable_idls}
  ${appendable_commands}
  DEPENDS ${mangled} ${CMAKE_CURRENT_SOURCE_DIR}/strip_final.cmake
  COMMENT "IDL with appendable types for Cyclone DDS"
  VERBATIM)
set(cyclone_sources_appendable)
foreach(idl ${ros_idl_names})
  get_filename_component(dir ${idl} DIRECTORY)
  add_custom_command(
    OUTPUT ${cyclone_gen_appendable}/${idl}.c ${cyclone_gen_appendable}/${idl}.h
    COMMAND ${CMAKE_COMMAND} -E make_directory ${cyclone_gen_appendable}/${dir}
    COMMAND ${IDLC} -x appendable -I ${ros_idl_appendable} -b ${ros_idl_appendable} -o ${cyclone_gen_appendable}
            ${ros_idl_appendable}/${idl}.idl
    DEPENDS ${appendable_idls}
    COMMENT "idlc -x appendable ${idl}.idl"
    VERBATIM)
  list(APPEND cyclone_sources_appendable ${cyclone_gen_appendable}/${idl}.c)
endforeach()
# Only the topic types' descriptors are linked into the node, renamed (the
# generated names are those of the final types').
set(appendable_topic_types confgate_msgs/msg/Detection confgate_msgs/msg/HeadingCommand confgate_msgs/msg/GateStatus
    vision_msgs/msg/Detection2DArray)
set(appendable_objects)
foreach(type ${appendable_topic_types})
  string(REPLACE "/" "_" symbol ${type})
  string(REPLACE "_msg_" "_msg_dds__" symbol ${symbol})
  list(APPEND appendable_objects ${cyclone_gen_appendable}/${type}.c)
  set_source_files_properties(${cyclone_gen_appendable}/${type}.c PROPERTIES
    COMPILE_DEFINITIONS "${symbol}__desc=${symbol}__appendable_desc")
endforeach()
# Every generated file, for the tests' appendable peers (another folder's
# targets can wait for a target, not for a file).
set(appendable_headers ${cyclone_sources_appendable})
list(TRANSFORM appendable_headers REPLACE "[.]c$" ".h")
add_custom_target(confgate_msgs_cyclone_appendable_sources DEPENDS ${cyclone_sources_appendable} ${appendable_headers})
add_library(confgate_msgs_cyclone_appendable OBJECT ${appendable_objects})
set_target_properties(confgate_msgs_cyclone_appendable PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(confgate_msgs_cyclone_appendable SYSTEM PRIVATE ${cyclone_gen_appendable})
target_link_libraries(confgate_msgs_cyclone_appendable PRIVATE CycloneDDS::ddsc)
add_dependencies(confgate_msgs_cyclone_appendable confgate_msgs_cyclone_appendable_sources)  # headers they include
add_library(confgate_msgs_cyclone STATIC ${cyclone_sources} cyclone/confgate_cyclone_types.c
            $<TARGET_OBJECTS:confgate_msgs_cyclone_appendable>)
set_target_properties(confgate_msgs_cyclone PROPERTIES POSITION_INDEPENDENT_CODE ON)
# Private: the generated headers share names with Fast DDS's; users see confgate_cyclone_types.h.
target_include_directories(confgate_msgs_cyclone SYSTEM PRIVATE ${cyclone_gen})
target_include_directories(confgate_msgs_cyclone PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/cyclone)
target_link_libraries(confgate_msgs_cyclone PUBLIC CycloneDDS::ddsc)
set(CONFGATE_ROS_IDL_DIR ${ros_idl} PARENT_SCOPE)
set(CONFGATE_CYCLONE_GEN ${cyclone_gen} PARENT_SCOPE)
set(CONFGATE_CYCLONE_GEN_APPENDABLE ${cyclone_gen_appendable} PARENT_SCOPE)
set(CONFGATE_CYCLONE_SOURCES_APPENDABLE ${cyclone_sources_appendable} PARENT_SCOPE)
set(CONFGATE_ROS_IDLS ${mangled} PARENT_SCOPE)
set(CONFGATE_ROS_IDL_NAMES ${ros_idl_names} PARENT_SCOPE)
