# The core library: loader, decision engine, metrics, replay.
add_library(confgate_runtime SHARED
  src/csv.cpp
  src/decision_engine.cpp
  src/gate_builder.cpp
  src/gate_config.cpp
  src/loader.cpp
  src/manifest.cpp
  src/metrics.cpp
  src/parameter_input.cpp
  src/replay.cpp
  src/replay_input.cpp)
add_library(confgate::runtime ALIAS confgate_runtime)
set_target_properties(confgate_runtime PROPERTIES EXPORT_NAME runtime VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
target_include_directories(confgate_runtime PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(confgate_runtime
  PUBLIC confgate_sdk
  PRIVATE yaml-cpp tinyxml2::tinyxml2 ${CMAKE_DL_LIBS})
target_compile_definitions(confgate_runtime PRIVATE
  CONFGATE_INSTALL_PLUGIN_DIR="${CMAKE_INSTALL_FULL_LIBDIR}/confgate/plugins")
confgate_set_warnings(confgate_runtime)

add_executable(confgate
  cli/main.cpp
  cli/plugins_command.cpp
  cli/replay_command.cpp)
target_link_libraries(confgate PRIVATE confgate_runtime CLI11::CLI11)
target_compile_definitions(confgate PRIVATE CONFGATE_VERSION="${PROJECT_VERSION}")
confgate_set_warnings(confgate)
# Plugins are loaded at run time, but building the CLI should build them too.
add_dependencies(confgate confgate_area_proxy confgate_stability_proxy confgate_freeze_hold confgate_blend_hold)

install(TARGETS confgate_runtime EXPORT confgateTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS confgate RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/confgate DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
