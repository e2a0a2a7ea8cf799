# confgate_add_plugin(<target> SOURCES <src>... MANIFEST <file.xml>
#                     [OUTPUT_DIRECTORY <dir>] [INSTALL_DESTINATION <dir>])
#
# Builds one plugin library (hidden visibility, only the descriptor entry point
# exported) and places its manifest beside it, so a directory holding both can
# be put on CONFGATE_PLUGIN_PATH. Works in-tree and for out-of-tree plugins
# after find_package(confgate).
function(confgate_add_plugin target)
  cmake_parse_arguments(ARG "" "MANIFEST;OUTPUT_DIRECTORY;INSTALL_DESTINATION" "SOURCES" ${ARGN})
  if(NOT ARG_SOURCES OR NOT ARG_MANIFEST)
    message(FATAL_ERROR "confgate_add_plugin(${target}): SOURCES and MANIFEST are required")
  endif()
  if(NOT ARG_OUTPUT_DIRECTORY)
    if(CONFGATE_BUILD_PLUGIN_DIR)
      set(ARG_OUTPUT_DIRECTORY ${CONFGATE_BUILD_PLUGIN_DIR})
    else()
      set(ARG_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
    endif()
  endif()
  add_library(${target} MODULE ${ARG_SOURCES})
  if(TARGET confgate_sdk)
    target_link_libraries(${target} PRIVATE confgate_sdk)
  else()
    target_link_libraries(${target} PRIVATE confgate::sdk)
  endif()
  set_target_properties(${target} PROPERTIES
    PREFIX "lib"
    CXX_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON
    LIBRARY_OUTPUT_DIRECTORY ${ARG_OUTPUT_DIRECTORY})
  target_compile_features(${target} PRIVATE cxx_std_20)
  if(COMMAND confgate_set_warnings)
    confgate_set_warnings(${target})
  endif()
  get_filename_component(manifest_name ${ARG_MANIFEST} NAME)
  configure_file(${ARG_MANIFEST} ${ARG_OUTPUT_DIRECTORY}/${manifest_name} COPYONLY)
  if(ARG_INSTALL_DESTINATION)
    install(TARGETS ${target} LIBRARY DESTINATION ${ARG_INSTALL_DESTINATION})
    install(FILES ${ARG_MANIFEST} DESTINATION ${ARG_INSTALL_DESTINATION})
  endif()
endfunction()
