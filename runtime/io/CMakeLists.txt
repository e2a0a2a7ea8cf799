# Files in and out: CSV reading, replay input and the replay itself, the DUT
# importer, predictor runs over a table, output files.
add_library(confgate_io STATIC
  src/csv.cpp
  src/detections_csv.cpp
  src/dut_import.cpp
  src/mcap.cpp
  src/output_file.cpp
  src/predictor_runner.cpp
  src/replay.cpp
  src/replay_input.cpp
)
set_target_properties(confgate_io PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(confgate_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)
target_link_libraries(confgate_io PUBLIC confgate_core confgate_presets Threads::Threads PRIVATE nlohmann_json::nlohmann_json PkgConfig::ZSTD PkgConfig::LZ4)
confgate_set_warnings(confgate_io)
