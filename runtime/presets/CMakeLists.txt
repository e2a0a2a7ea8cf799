# The paper's composition as data: the shipped preset (paper_gate.yaml, copied
# to share/confgate/presets) and the names the paper's CLI flags need, so the
# core names no plugin class.
add_library(confgate_presets STATIC src/paper_gate.cpp)
set_target_properties(confgate_presets PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(confgate_presets PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(confgate_presets PUBLIC confgate_core)
confgate_set_warnings(confgate_presets)
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/paper_gate.yaml ${PROJECT_BINARY_DIR}/share/confgate/presets/paper_gate.yaml
               COPYONLY)
