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
set(generated_sources)
foreach(idl ${CONFGATE_IDL_FILES})
  get_filename_component(dir ${idl} DIRECTORY)
  get_filename_component(name ${idl} NAME)
  set(out ${CONFGATE_IDL_GEN}/${dir})
  set(files ${out}/${name}.cxx ${out}/${name}.h ${out}/${name}PubSubTypes.cxx ${out}/${name}PubSubTypes.h)
  add_custom_command(
    OUTPUT ${files}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${out}
    # -typeros2: ROS 2 type names (pkg::msg::dds_::Type_); -cs: case sensitive;
    # no -typeobject, which ROS-facing types must not carry.
    COMMAND ${FASTDDSGEN} -typeros2 -cs -replace -d ${out} -I ${CMAKE_CURRENT_SOURCE_DIR}
            ${CMAKE_CURRENT_SOURCE_DIR}/${idl}.idl
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${idl}.idl
    COMMENT "fastddsgen ${idl}.idl"
    VERBATIM)
  list(APPEND generated_sources ${out}/${name}.cxx ${out}/${name}PubSubTypes.cxx)
endforeach()

add_library(confgate_msgs STATIC ${generated_sources})
set_target_properties(confgate_msgs PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(confgate_msgs SYSTEM PUBLIC ${CONFGATE_IDL_GEN})
target_link_libraries(confgate_msgs PUBLIC fastrtps fastcdr)
