cmake_minimum_required(VERSION 3.16)
project(feature_tracker)

find_package(catkin REQUIRED COMPONENTS
  roscpp std_msgs sensor_msgs cv_bridge image_transport camera_model diagnostic_updater)
find_package(Eigen3 REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs video calib3d)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES feature_tracker_core
  CATKIN_DEPENDS camera_model
  DEPENDS OpenCV
)

# ROS-free core: plain C++17 on OpenCV/Eigen and camera_model.
add_library(feature_tracker_core
  src/tracker_params.cc
  src/field_of_view_mask.cc
  src/publish_rate_limiter.cc
  src/clahe_equalizer.cc
  src/masked_corner_detector.cc
  src/fundamental_outlier_rejector.cc
  src/frame_result.cc
  src/feature_tracker.cc
  src/track_drawing.cc
  src/image_stream_health.cc
)
target_include_directories(feature_tracker_core PUBLIC
  include ${EIGEN3_INCLUDE_DIR} ${OpenCV_INCLUDE_DIRS})
target_link_libraries(feature_tracker_core PUBLIC camera_model ${OpenCV_LIBS})
# The per-pixel loops (corner response, CLAHE blending) need full auto-vectorization (and sqrt
# without errno).
set_source_files_properties(src/masked_corner_detector.cc src/clahe_equalizer.cc PROPERTIES
  COMPILE_OPTIONS "-O3;-fno-math-errno")

# Thin ROS node: converts messages, calls the core.
add_executable(feature_tracker_node src/node/feature_tracker_node.cc)
set_target_properties(feature_tracker_node PROPERTIES OUTPUT_NAME feature_tracker)
target_include_directories(feature_tracker_node SYSTEM PRIVATE ${catkin_INCLUDE_DIRS})
target_link_libraries(feature_tracker_node feature_tracker_core ${catkin_LIBRARIES})
add_dependencies(feature_tracker_node ${catkin_EXPORTED_TARGETS})

# Test helpers (test/: rendered synthetic scenes, the real EuRoC images): code outside test/ (the
# benchmark) reaches them through this target only.
add_library(feature_tracker_test_utils STATIC test/synthetic_scene.cc)
target_include_directories(feature_tracker_test_utils PUBLIC test)
target_link_libraries(feature_tracker_test_utils PUBLIC feature_tracker_core)

# Speed benchmark (not a test): ms per frame on the real images and on rendered frames.
add_executable(feature_tracker_benchmark benchmark/feature_tracker_benchmark.cc)
target_link_libraries(feature_tracker_benchmark feature_tracker_test_utils)
target_compile_definitions(feature_tracker_benchmark PRIVATE
  VINS_SHARED_DATA_DIR="${VINS_SHARED_DATA_DIR}" VINS_REPO_DIR="${VINS_REPO_DIR}")
# Track statistics over an image folder (features per frame, track length, RANSAC inliers, CPU).
add_executable(feature_tracker_stats benchmark/feature_tracker_stats.cc)
target_link_libraries(feature_tracker_stats feature_tracker_test_utils)  # asl_images.h

install(TARGETS feature_tracker_core feature_tracker_node
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY include/feature_tracker/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})


if(CATKIN_ENABLE_TESTING)
  vins_add_gtest(feature_tracker_test_image_stream_health test/test_image_stream_health.cc
    LIBRARIES feature_tracker_core)
  vins_add_gtest(feature_tracker_test_params test/test_tracker_params.cc
    LIBRARIES feature_tracker_core)
  vins_add_gtest(feature_tracker_test_field_of_view_mask test/test_field_of_view_mask.cc
    LIBRARIES feature_tracker_core)
  vins_add_gtest(feature_tracker_test_rate_limiter test/test_publish_rate_limiter.cc
    LIBRARIES feature_tracker_core)
  vins_add_gtest(feature_tracker_test_corner_detector test/test_masked_corner_detector.cc
    LIBRARIES feature_tracker_core)
  vins_add_gtest(feature_tracker_test_clahe test/test_clahe_equalizer.cc
    LIBRARIES feature_tracker_core)
  vins_add_gtest(feature_tracker_test_outlier_rejector test/test_fundamental_outlier_rejector.cc
    LIBRARIES feature_tracker_core)
  vins_add_gtest(feature_tracker_test_euroc test/test_tracker_euroc.cc
    LIBRARIES feature_tracker_core)
  vins_add_gtest(feature_tracker_test_bad_input test/test_tracker_bad_input.cc
    LIBRARIES feature_tracker_core)
  vins_add_gtest(feature_tracker_test_synthetic test/test_tracker_synthetic.cc
    LIBRARIES feature_tracker_test_utils)

  find_package(rostest REQUIRED)
  add_rostest(test/feature_tracker_node.test DEPENDENCIES feature_tracker_node)
endif()
