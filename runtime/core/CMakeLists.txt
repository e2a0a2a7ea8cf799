# The runtime half of the SDK, and the only runtime library installed for
# find_package(confgate): plugin loading and manifests, parameters, the
# decision engine, GateCore and escalation, gate configs, metrics. Its
# headers need nothing but the SDK and the standard library.

# YAML reading helpers shared with evaluation and node: internal, not installed.
add_library(confgate_yaml_support INTERFACE)
target_include_directories(confgate_yaml_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/yaml)
target_link_libraries(confgate_yaml_support INTERFACE yaml-cpp)

add_library(confgate_core SHARED
  src/decision_engine.cpp
  src/escalation.cpp
  src/gate_builder.cpp
  src/gate_config.cpp
  src/gate_core.cpp
  src/loader.cpp
  src/manifest.cpp
  src/metrics.cpp
  src/parameter_input.cpp
  src/paths.cpp
  src/sample_validation.cpp
  src/stamp.cpp
  src/text.cpp)
add_library(confgate::core ALIAS confgate_core)
set_target_properties(confgate_core PROPERTIES EXPORT_NAME core VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
target_include_directories(confgate_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(confgate_core
  PUBLIC confgate_sdk
  PRIVATE Threads::Threads confgate_yaml_support tinyxml2::tinyxml2 ${CMAKE_DL_LIBS})
file(RELATIVE_PATH CONFGATE_LIB_TO_DATA ${CMAKE_INSTALL_FULL_LIBDIR} ${CMAKE_INSTALL_FULL_DATADIR}/confgate)
target_compile_definitions(confgate_core PRIVATE
  CONFGATE_INSTALL_PLUGIN_DIR="${CMAKE_INSTALL_FULL_LIBDIR}/confgate/plugins"
  CONFGATE_LIB_TO_DATA="${CONFGATE_LIB_TO_DATA}")
confgate_set_warnings(confgate_core)
install(TARGETS confgate_core EXPORT confgateTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/confgate DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

# Every installed header compiles on its own, against the SDK only.
file(GLOB CONFGATE_CORE_HEADERS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}/include CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/include/confgate/core/*.hpp)
set(header_checks)
foreach(header ${CONFGATE_CORE_HEADERS})
  string(MAKE_C_IDENTIFIER ${header} name)
  set(check ${CMAKE_CURRENT_BINARY_DIR}/header_checks/${name}.cpp)
  file(CONFIGURE OUTPUT ${check} CONTENT "#include <${header}>\n")
  list(APPEND header_checks ${check})
endforeach()
add_library(confgate_core_header_checks OBJECT ${header_checks})
target_link_libraries(confgate_core_header_checks PRIVATE confgate_core)
confgate_set_warnings(confgate_core_header_checks)
