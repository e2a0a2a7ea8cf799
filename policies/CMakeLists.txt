# The paper's two HOLD policies, one shared library each.
confgate_add_plugin(confgate_freeze_hold
  SOURCES freeze/freeze_hold.cpp
  MANIFEST freeze/confgate_freeze_hold.xml
  INSTALL_DESTINATION ${CONFGATE_PLUGIN_SUBDIR})
confgate_add_plugin(confgate_blend_hold
  SOURCES blend/blend_hold.cpp
  MANIFEST blend/confgate_blend_hold.xml
  INSTALL_DESTINATION ${CONFGATE_PLUGIN_SUBDIR})
# Two command-shaping policies in one library (one entry point, a class table).
confgate_add_plugin(confgate_shaping_policies
  SOURCES shaping/shaping_policies.cpp
  MANIFEST shaping/confgate_shaping_policies.xml
  INSTALL_DESTINATION ${CONFGATE_PLUGIN_SUBDIR})
