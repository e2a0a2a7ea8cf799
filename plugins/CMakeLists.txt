# The plugin SDK: header-only, the only thing a plugin author links against.
add_library(confgate_sdk INTERFACE)
add_library(confgate::sdk ALIAS confgate_sdk)
set_target_properties(confgate_sdk PROPERTIES EXPORT_NAME sdk)
target_include_directories(confgate_sdk INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/sdk/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(confgate_sdk INTERFACE cxx_std_20)
install(TARGETS confgate_sdk EXPORT confgateTargets)
install(DIRECTORY sdk/include/confgate DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES sdk/schema/plugin_manifest.xsd DESTINATION ${CMAKE_INSTALL_DATADIR}/confgate)

# Built-in plugins that are neither proxies nor policies, and their support
# libraries (static, PIC, linked into the plugins and the CLI).
add_subdirectory(vision)

add_library(confgate_ann_model STATIC predictors/ann/ann_model.cpp predictors/ann/ann_batch_kernel.cpp)
# The kernel alone: vector exp from libmvec needs -ffast-math; omp simd pragmas only.
set_source_files_properties(predictors/ann/ann_batch_kernel.cpp PROPERTIES COMPILE_OPTIONS "-ffast-math;-ffp-contract=fast;-fopenmp-simd;-Wno-psabi")
set_target_properties(confgate_ann_model PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(confgate_ann_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/predictors/ann/include)
target_link_libraries(confgate_ann_model PUBLIC confgate_sdk PRIVATE opencv_core opencv_ml)
confgate_set_warnings(confgate_ann_model)

confgate_add_plugin(confgate_ann_predictor
  SOURCES predictors/ann/ann_predictor.cpp
  MANIFEST predictors/ann/confgate_ann_predictor.xml
  INSTALL_DESTINATION ${CONFGATE_PLUGIN_SUBDIR})
target_link_libraries(confgate_ann_predictor PRIVATE confgate_ann_model)

# ONNX files are loaded and probed first in a child with bounded memory and time.
add_library(confgate_dnn_load STATIC dnn_load/bounded_load.cpp)
set_target_properties(confgate_dnn_load PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(confgate_dnn_load PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/dnn_load)
target_link_libraries(confgate_dnn_load PUBLIC opencv_core opencv_dnn)
confgate_set_warnings(confgate_dnn_load)

confgate_add_plugin(confgate_onnx_predictor
  SOURCES predictors/onnx/onnx_predictor.cpp
  MANIFEST predictors/onnx/confgate_onnx_predictor.xml
  INSTALL_DESTINATION ${CONFGATE_PLUGIN_SUBDIR})
target_link_libraries(confgate_onnx_predictor PRIVATE confgate_dnn_load opencv_core opencv_dnn)

confgate_add_plugin(confgate_pinhole_predictor
  SOURCES predictors/pinhole/pinhole_predictor.cpp
  MANIFEST predictors/pinhole/confgate_pinhole_predictor.xml
  INSTALL_DESTINATION ${CONFGATE_PLUGIN_SUBDIR})
target_link_libraries(confgate_pinhole_predictor PRIVATE confgate_vision)

# The ground track (homography + Kalman filter), header-only: the motion,
# oriented-box and fusion predictors and the speed proxy each compile it in.
add_library(confgate_ground_track INTERFACE)
target_include_directories(confgate_ground_track INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/predictors/track/include)
target_link_libraries(confgate_ground_track INTERFACE confgate_sdk Eigen3::Eigen)

confgate_add_plugin(confgate_motion_predictor
  SOURCES predictors/motion/motion_predictor.cpp
  MANIFEST predictors/motion/confgate_motion_predictor.xml
  INSTALL_DESTINATION ${CONFGATE_PLUGIN_SUBDIR})
target_link_libraries(confgate_motion_predictor PRIVATE confgate_ground_track)

confgate_add_plugin(confgate_oriented_box_predictor
  SOURCES predictors/oriented_box/oriented_box_predictor.cpp
  MANIFEST predictors/oriented_box/confgate_oriented_box_predictor.xml
  INSTALL_DESTINATION ${CONFGATE_PLUGIN_SUBDIR})
target_link_libraries(confgate_oriented_box_predictor PRIVATE confgate_ground_track)

confgate_add_plugin(confgate_fusion_predictor
  SOURCES predictors/fusion/fusion_predictor.cpp
  MANIFEST predictors/fusion/confgate_fusion_predictor.xml
  INSTALL_DESTINATION ${CONFGATE_PLUGIN_SUBDIR})
target_link_libraries(confgate_fusion_predictor PRIVATE confgate_ground_track confgate_ann_model)

confgate_add_plugin(confgate_simulated_camera
  SOURCES sources/sim/simulated_camera.cpp
  MANIFEST sources/sim/confgate_simulated_camera.xml
  INSTALL_DESTINATION ${CONFGATE_PLUGIN_SUBDIR})
target_link_libraries(confgate_simulated_camera PRIVATE confgate_vision)

confgate_add_plugin(confgate_video_detector
  SOURCES sources/video/video_detector.cpp
  MANIFEST sources/video/confgate_video_detector.xml
  INSTALL_DESTINATION ${CONFGATE_PLUGIN_SUBDIR})
target_link_libraries(confgate_video_detector PRIVATE confgate_vision opencv_imgcodecs opencv_videoio)

# YOLO output decoding (static, PIC): the DnnDetector and its unit tests.
add_library(confgate_yolo_decoder STATIC sources/dnn/yolo_decoder.cpp)
set_target_properties(confgate_yolo_decoder PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(confgate_yolo_decoder PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/sources/dnn)
target_link_libraries(confgate_yolo_decoder PUBLIC opencv_core PRIVATE opencv_dnn opencv_imgproc)
confgate_set_warnings(confgate_yolo_decoder)

confgate_add_plugin(confgate_dnn_detector
  SOURCES sources/dnn/dnn_detector.cpp
  MANIFEST sources/dnn/confgate_dnn_detector.xml
  INSTALL_DESTINATION ${CONFGATE_PLUGIN_SUBDIR})
target_link_libraries(confgate_dnn_detector PRIVATE confgate_dnn_load confgate_yolo_decoder opencv_dnn opencv_imgcodecs opencv_videoio)

set(CONFGATE_BUILTIN_PLUGINS
  confgate_area_proxy confgate_stability_proxy confgate_score_proxy confgate_innovation_proxy
  confgate_freeze_hold confgate_blend_hold confgate_shaping_policies
  confgate_uncertainty_proxy confgate_speed_proxy
  confgate_ann_predictor confgate_onnx_predictor confgate_pinhole_predictor
  confgate_motion_predictor confgate_oriented_box_predictor confgate_fusion_predictor
  confgate_simulated_camera confgate_video_detector confgate_dnn_detector
  CACHE INTERNAL "every built-in plugin target")
