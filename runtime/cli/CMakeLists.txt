# The product CLI: `confgate replay | eval | sim | node | demo | ...`. The
# commands that need DDS or OpenCV are libraries of their own, loaded only
# when they run (module_commands.hpp): the other commands start without
# loading Fast DDS, Cyclone DDS, OpenSSL or OpenCV.
add_executable(confgate
  main.cpp
  bag_command.cpp
  dataset_command.cpp
  plugins_command.cpp
  predict_command.cpp
  replay_command.cpp
  sim_command.cpp)
target_include_directories(confgate PRIVATE render)
target_link_libraries(confgate PRIVATE confgate_io confgate_node_inputs CLI11::CLI11 nlohmann_json::nlohmann_json
                      ${CMAKE_DL_LIBS})
target_compile_definitions(confgate PRIVATE CONFGATE_VERSION="${PROJECT_VERSION}")
confgate_set_warnings(confgate)
# Plugins are loaded at run time, but building the CLI should build them too.
add_dependencies(confgate ${CONFGATE_BUILTIN_PLUGINS})
install(TARGETS confgate RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

add_library(confgate_cli_dds MODULE dds_module.cpp node_command.cpp demo_command.cpp security_command.cpp)
target_link_libraries(confgate_cli_dds PRIVATE confgate_node CLI11::CLI11 nlohmann_json::nlohmann_json)
add_library(confgate_cli_evaluation MODULE evaluation_module.cpp eval_command.cpp train_command.cpp)
target_link_libraries(confgate_cli_evaluation PRIVATE confgate_evaluation confgate_ann_model CLI11::CLI11
                      nlohmann_json::nlohmann_json)
foreach(module confgate_cli_dds confgate_cli_evaluation)
  set_target_properties(${module} PROPERTIES PREFIX "lib" CXX_VISIBILITY_PRESET hidden
    LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
  confgate_set_warnings(${module})
  add_dependencies(confgate ${module})
endforeach()
install(TARGETS confgate_cli_dds confgate_cli_evaluation LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})

# PNG rendering for `confgate sim --render`, dlopen()ed on demand so the CLI
# itself does not load OpenCV's image codecs (a third of its start-up time).
add_library(confgate_render MODULE render/frame_renderer.cpp)
set_target_properties(confgate_render PROPERTIES PREFIX "lib" CXX_VISIBILITY_PRESET hidden
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
target_link_libraries(confgate_render PRIVATE confgate_sdk opencv_core opencv_imgproc opencv_imgcodecs)
confgate_set_warnings(confgate_render)
add_dependencies(confgate confgate_render)
install(TARGETS confgate_render LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
