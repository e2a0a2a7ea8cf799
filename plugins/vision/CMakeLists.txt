# Camera/UGV geometry, scenarios, the simulator, the renderer and the pixel
# detectors: linked (static, PIC) into the source plugins and the tests.
add_library(confgate_vision STATIC
  src/camera_model.cpp
  src/detector.cpp
  src/renderer.cpp
  src/scenario.cpp
  src/simulator.cpp
  src/ugv_model.cpp)
set_target_properties(confgate_vision PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(confgate_vision PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(confgate_vision
  PUBLIC confgate_sdk opencv_core opencv_imgproc opencv_video
  PRIVATE opencv_calib3d)
confgate_set_warnings(confgate_vision)
