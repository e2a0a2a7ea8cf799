# The plugin SDK: header-only, the only thing a plugin author links against.
add_library(confgate_sdk INTERFACE)
add_library(confgate::sdk ALIAS confgate_sdk)
set_target_properties(confgate_sdk PROPERTIES EXPORT_NAME sdk)
target_include_directories(confgate_sdk INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/sdk/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(confgate_sdk INTERFACE cxx_std_20)
install(TARGETS confgate_sdk EXPORT confgateTargets)
install(DIRECTORY sdk/include/confgate DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES sdk/schema/plugin_manifest.xsd DESTINATION ${CMAKE_INSTALL_DATADIR}/confgate)
