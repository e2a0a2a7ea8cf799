# Out-of-tree confgate plugins built against an installed confgate: one
# library with a reliability proxy and a hold policy.
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=/path/to/confgate/prefix
#   cmake --build build
#   CONFGATE_PLUGIN_PATH=$PWD/build confgate replay DATA.csv --config gate.yaml
#   CONFGATE_PLUGIN_PATH=$PWD/build confgate eval --config experiment.yaml --out eval
cmake_minimum_required(VERSION 3.25)
project(example_plugins LANGUAGES CXX)

find_package(confgate 0.2 REQUIRED)

# Builds libexample_plugins.so with only the entry point exported and
# copies the manifest next to it, so the build directory is a plugin dir.
confgate_add_plugin(example_plugins
  SOURCES example_plugins.cpp
  MANIFEST example_plugins.xml
  OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
  INSTALL_DESTINATION ${CONFGATE_PLUGIN_INSTALL_DIR})
