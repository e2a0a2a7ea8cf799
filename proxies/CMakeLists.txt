# One shared library per built-in reliability proxy.
confgate_add_plugin(confgate_area_proxy
  SOURCES area/area_proxy.cpp
  MANIFEST area/confgate_area_proxy.xml
  INSTALL_DESTINATION ${CONFGATE_PLUGIN_SUBDIR})
confgate_add_plugin(confgate_stability_proxy
  SOURCES stability/stability_proxy.cpp stability/window_spread.cpp
  MANIFEST stability/confgate_stability_proxy.xml
  INSTALL_DESTINATION ${CONFGATE_PLUGIN_SUBDIR})
# Its block kernel must round as its frame-by-frame path does, whatever -march
# a user builds with: no fused multiply-add in either.
target_compile_options(confgate_stability_proxy PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-ffp-contract=off>)
confgate_add_plugin(confgate_score_proxy
  SOURCES score/score_proxy.cpp
  MANIFEST score/confgate_score_proxy.xml
  INSTALL_DESTINATION ${CONFGATE_PLUGIN_SUBDIR})
# Eigen is header-only and private to the plugin: nothing of it crosses the ABI.
confgate_add_plugin(confgate_innovation_proxy
  SOURCES innovation/innovation_proxy.cpp
  MANIFEST innovation/confgate_innovation_proxy.xml
  INSTALL_DESTINATION ${CONFGATE_PLUGIN_SUBDIR})
target_link_libraries(confgate_innovation_proxy PRIVATE Eigen3::Eigen)
confgate_add_plugin(confgate_uncertainty_proxy
  SOURCES uncertainty/uncertainty_proxy.cpp
  MANIFEST uncertainty/confgate_uncertainty_proxy.xml
  INSTALL_DESTINATION ${CONFGATE_PLUGIN_SUBDIR})
confgate_add_plugin(confgate_speed_proxy
  SOURCES speed/speed_proxy.cpp
  MANIFEST speed/confgate_speed_proxy.xml
  INSTALL_DESTINATION ${CONFGATE_PLUGIN_SUBDIR})
target_link_libraries(confgate_speed_proxy PRIVATE confgate_ground_track)
