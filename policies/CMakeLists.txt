# One shared library per built-in HOLD policy.
confgate_add_plugin(confgate_freeze_hold
  SOURCES freeze/freeze_hold.cpp
  MANIFEST freeze/confgate_freeze_hold.xml
  INSTALL_DESTINATION ${CONFGATE_PLUGIN_SUBDIR})
confgate_add_plugin(confgate_blend_hold
  SOURCES blend/blend_hold.cpp
  MANIFEST blend/confgate_blend_hold.xml
  INSTALL_DESTINATION ${CONFGATE_PLUGIN_SUBDIR})
