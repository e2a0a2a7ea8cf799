cmake_minimum_required(VERSION 3.25)
project(confgate VERSION 0.2.0 LANGUAGES CXX C
        DESCRIPTION "Confidence-gated heading command issuance for UAV-UGV systems")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(CONFGATE_BUILD_TESTS "Build the unit and end-to-end tests" ON)
option(CONFGATE_BUILD_BENCHMARKS "Build the Google Benchmark suite" ON)
option(CONFGATE_FUZZ "Build the libFuzzer targets (clang; see scripts/fuzz.sh)" OFF)
set(CONFGATE_SANITIZE "" CACHE STRING "Sanitizers to enable, e.g. address,undefined")

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
include(cmake/CompilerWarnings.cmake)
include(cmake/Sanitizers.cmake)

# Build-tree layout mirrors the install layout so the runtime finds its
# plugins the same way in both (lib/confgate/plugins next to the runtime).
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
set(CONFGATE_PLUGIN_SUBDIR ${CMAKE_INSTALL_LIBDIR}/confgate/plugins)
set(CONFGATE_BUILD_PLUGIN_DIR ${PROJECT_BINARY_DIR}/lib/confgate/plugins)
set(CONFGATE_CMAKE_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/confgate)
# Installed executables and libraries find each other relative to themselves.
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")

find_package(yaml-cpp REQUIRED)
find_package(tinyxml2 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio video calib3d ml dnn)
find_package(fastrtps 2.9 REQUIRED)
find_package(fastcdr REQUIRED)
find_package(Threads REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
# Cyclone DDS: the XCDR2-only reader beside Fast DDS, and the test peers.
find_package(CycloneDDS REQUIRED)

include(cmake/ConfgatePlugin.cmake)

add_subdirectory(idl)
add_subdirectory(plugins)
add_subdirectory(proxies)
add_subdirectory(policies)
add_subdirectory(runtime)

# Measurement commands (confgate-bench), apart from the product CLI.
add_subdirectory(bench/commands)

if(CONFGATE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(CONFGATE_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
if(CONFGATE_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

# --- find_package(confgate) for plugin authors --------------------------------
install(EXPORT confgateTargets NAMESPACE confgate:: DESTINATION ${CONFGATE_CMAKE_INSTALL_DIR})
configure_package_config_file(cmake/confgateConfig.cmake.in
  ${PROJECT_BINARY_DIR}/confgateConfig.cmake
  INSTALL_DESTINATION ${CONFGATE_CMAKE_INSTALL_DIR}
  PATH_VARS CONFGATE_PLUGIN_SUBDIR)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/confgateConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES
  ${PROJECT_BINARY_DIR}/confgateConfig.cmake
  ${PROJECT_BINARY_DIR}/confgateConfigVersion.cmake
  cmake/ConfgatePlugin.cmake
  DESTINATION ${CONFGATE_CMAKE_INSTALL_DIR})
