# One shared library per built-in reliability proxy.
confgate_add_plugin(confgate_area_proxy
  SOURCES area/area_proxy.cpp
  MANIFEST area/confgate_area_proxy.xml
  INSTALL_DESTINATION ${CONFGATE_PLUGIN_SUBDIR})
confgate_add_plugin(confgate_stability_proxy
  SOURCES stability/stability_proxy.cpp
  MANIFEST stability/confgate_stability_proxy.xml
  INSTALL_DESTINATION ${CONFGATE_PLUGIN_SUBDIR})
