# An out-of-tree reliability proxy built against an installed confgate.
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=/path/to/confgate/prefix
#   cmake --build build
#   CONFGATE_PLUGIN_PATH=$PWD/build confgate replay DATA.csv --config gate.yaml
cmake_minimum_required(VERSION 3.25)
project(centroid_jump_proxy LANGUAGES CXX)

find_package(confgate 0.1 REQUIRED)

# Builds libcentroid_jump_proxy.so with only the entry point exported and
# copies the manifest next to it, so the build directory is a plugin dir.
confgate_add_plugin(centroid_jump_proxy
  SOURCES centroid_jump_proxy.cpp
  MANIFEST centroid_jump_proxy.xml
  OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
  INSTALL_DESTINATION ${CONFGATE_PLUGIN_INSTALL_DIR})
