cmake_minimum_required(VERSION 3.16)
project(vins_estimator)

find_package(catkin REQUIRED COMPONENTS
  roscpp std_msgs sensor_msgs nav_msgs geometry_msgs visualization_msgs
  tf2 tf2_ros cv_bridge camera_model rosbag feature_tracker diagnostic_msgs diagnostic_updater)
find_package(Ceres REQUIRED)
find_package(Eigen3 REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core calib3d)
find_package(Threads REQUIRED)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES vins_estimator_core
  CATKIN_DEPENDS roscpp std_msgs sensor_msgs nav_msgs geometry_msgs visualization_msgs
    tf2 tf2_ros cv_bridge camera_model rosbag diagnostic_msgs diagnostic_updater
)

# ---------------------------------------------------------------------------------------------
# ROS-free core library (plain C++17 + Eigen/Ceres/OpenCV): src/, src/factor/, src/initial/ and
# src/output/ (the files the estimator writes). Code that needs ROS goes to src/node/ (not part of
# the core).
add_library(vins_estimator_core
  src/bias_instability.cc
  src/clock_jump_detector.cc
  src/dense_cholesky.cc
  src/estimation_loop.cc
  src/estimator.cc
  src/estimator_params.cc
  src/feature_manager.cc
  src/health_monitor.cc
  src/heap_retention.cc
  src/imu_attitude_filter.cc
  src/imu_preintegration.cc
  src/imu_propagator.cc
  src/marginalization.cc
  src/measurement_buffer.cc
  src/normal_equations.cc
  src/odometry_covariance.cc
  src/relocalization.cc
  src/schur_dogleg_solver.cc
  src/simd.cc
  src/sliding_window.cc
  src/triangulation.cc
  src/window_initializer.cc
  src/window_optimizer.cc
  src/window_problem.cc
  src/factor/imu_factor.cc
  src/factor/marginalization_factor.cc
  src/factor/pose_manifold.cc
  src/factor/lens_resolution.cc
  src/factor/projection_factor.cc
  src/factor/projection_geometry.cc
  src/factor/projection_td_factor.cc
  src/factor/standstill_factor.cc
  src/factor/distance_prior_factor.cc
  src/initial/gravity_aligned_world.cc
  src/initial/initial_extrinsic_rotation.cc
  src/initial/initial_sfm.cc
  src/initial/relative_pose.cc
  src/initial/sfm_reprojection_cost.cc
  src/initial/sfm_trail.cc
  src/initial/rest_start_pose.cc
  src/initial/standstill.cc
  src/initial/visual_inertial_alignment.cc
  src/output/covariance_io.cc
  src/output/extrinsic_writer.cc
  src/output/result_writer.cc
)
target_include_directories(vins_estimator_core PUBLIC include ${EIGEN3_INCLUDE_DIR})
target_link_libraries(vins_estimator_core PUBLIC camera_model Ceres::ceres ${OpenCV_LIBS})
target_link_libraries(vins_estimator_core PRIVATE Threads::Threads)

# ---------------------------------------------------------------------------------------------
# ROS side: message conversion and publishing (vins_estimator_ros; public header
# include/vins_estimator/ros_io/message_conversion.h, the rest private in src/node/), the node
# `vins_estimator`, and the offline bag runner `vins_offline` (src/offline/: rosbag, no roscore;
# public API include/vins_estimator/offline/: bag_runner.h, command_line.h, run_statistics.h,
# which pose_graph_offline builds on). No src/ folder is exported.
add_library(vins_estimator_ros
  src/node/message_conversion.cc
  src/node/markers.cc
  src/node/estimator_publisher.cc
)
target_include_directories(vins_estimator_ros PRIVATE src)
target_include_directories(vins_estimator_ros SYSTEM PUBLIC ${catkin_INCLUDE_DIRS})
target_link_libraries(vins_estimator_ros PUBLIC vins_estimator_core ${catkin_LIBRARIES})
add_dependencies(vins_estimator_ros ${catkin_EXPORTED_TARGETS})

add_executable(vins_estimator_node src/node/estimator_node.cc)
set_target_properties(vins_estimator_node PROPERTIES OUTPUT_NAME vins_estimator)
target_include_directories(vins_estimator_node PRIVATE src)
target_link_libraries(vins_estimator_node vins_estimator_ros Threads::Threads)

add_library(vins_estimator_offline
  src/offline/bag_runner.cc
  src/offline/command_line.cc
  src/offline/run_statistics.cc
)
target_include_directories(vins_estimator_offline PRIVATE src)
target_link_libraries(vins_estimator_offline PUBLIC vins_estimator_ros feature_tracker_core)
# Where a config outside the project finds config/ and support_files/ (chooseVinsFolder).
target_compile_definitions(vins_estimator_offline PRIVATE VINS_SOURCE_FOLDER="${VINS_REPO_DIR}"
  VINS_INSTALLED_FOLDER="${CMAKE_INSTALL_PREFIX}/share/vins_mono")
add_executable(vins_offline src/offline/vins_offline.cc)
target_link_libraries(vins_offline vins_estimator_offline)

# Install space: the node, the offline runner, the shared libraries they load, public headers
# and the launch files (config/ and the vocabulary are installed by the root package vins_mono).
install(TARGETS vins_estimator_core vins_estimator_ros vins_estimator_offline
    vins_estimator_node vins_offline
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY include/vins_estimator/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
install(DIRECTORY launch/ DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION}/launch)

# ---------------------------------------------------------------------------------------------
# Test helpers (header-only, test/*.h: simulated windows, synthetic motion, random states): code
# outside test/ (the benchmarks) reaches them through this target only.
add_library(vins_estimator_test_utils INTERFACE)
target_include_directories(vins_estimator_test_utils INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/test)
target_link_libraries(vins_estimator_test_utils INTERFACE vins_estimator_core)

# Benchmarks (not tests; figures go to docs/benchmarks.md).
add_executable(vins_estimator_benchmark_factors benchmark/benchmark_factors.cc)
target_link_libraries(vins_estimator_benchmark_factors vins_estimator_test_utils)
add_executable(vins_estimator_benchmark_initialization benchmark/benchmark_initialization.cc)
target_link_libraries(vins_estimator_benchmark_initialization vins_estimator_test_utils)

# ---------------------------------------------------------------------------------------------
# Tests: one gtest binary vins_estimator_test_<name> per test/test_<name>.cc.
if(CATKIN_ENABLE_TESTING)
  vins_add_gtest(vins_estimator_test_bias_instability test/test_bias_instability.cc
    LIBRARIES vins_estimator_core)
  vins_add_gtest(vins_estimator_test_clock_jump_detector test/test_clock_jump_detector.cc
    LIBRARIES vins_estimator_core)
  vins_add_gtest(vins_estimator_test_covariance_io test/test_covariance_io.cc
    LIBRARIES vins_estimator_core)
  vins_add_gtest(vins_estimator_test_estimation_loop test/test_estimation_loop.cc
    LIBRARIES vins_estimator_core)
  vins_add_gtest(vins_estimator_test_estimator_params test/test_estimator_params.cc
    LIBRARIES vins_estimator_core)
  vins_add_gtest(vins_estimator_test_estimator_simulated test/test_estimator_simulated.cc
    LIBRARIES vins_estimator_core)
  vins_add_gtest(vins_estimator_test_extrinsic_writer test/test_extrinsic_writer.cc
    LIBRARIES vins_estimator_core)
  vins_add_gtest(vins_estimator_test_factors_allocation_free test/test_factors_allocation_free.cc
    LIBRARIES vins_estimator_core)
  vins_add_gtest(vins_estimator_test_feature_manager test/test_feature_manager.cc
    LIBRARIES vins_estimator_core)
  vins_add_gtest(vins_estimator_test_health_monitor test/test_health_monitor.cc
    LIBRARIES vins_estimator_core)
  vins_add_gtest(vins_estimator_test_heap_retention test/test_heap_retention.cc
    LIBRARIES vins_estimator_core)
  vins_add_gtest(vins_estimator_test_imu_attitude_filter test/test_imu_attitude_filter.cc
    LIBRARIES vins_estimator_core)
  vins_add_gtest(vins_estimator_test_imu_factor test/test_imu_factor.cc
    LIBRARIES vins_estimator_core)
  vins_add_gtest(vins_estimator_test_imu_preintegration test/test_imu_preintegration.cc
    LIBRARIES vins_estimator_core)
  vins_add_gtest(vins_estimator_test_imu_preintegration_euroc test/test_imu_preintegration_euroc.cc
    LIBRARIES vins_estimator_core)
  vins_add_gtest(vins_estimator_test_imu_propagator test/test_imu_propagator.cc
    LIBRARIES vins_estimator_core)
  vins_add_gtest(vins_estimator_test_initial_alignment test/test_initial_alignment.cc
    LIBRARIES vins_estimator_core)
  vins_add_gtest(vins_estimator_test_initial_extrinsic_rotation
    test/test_initial_extrinsic_rotation.cc LIBRARIES vins_estimator_core)
  vins_add_gtest(vins_estimator_test_initial_sfm test/test_initial_sfm.cc
    LIBRARIES vins_estimator_core)
  vins_add_gtest(vins_estimator_test_marginalization test/test_marginalization.cc
    LIBRARIES vins_estimator_core)
  vins_add_gtest(vins_estimator_test_measurement_buffer test/test_measurement_buffer.cc
    LIBRARIES vins_estimator_core)
  vins_add_gtest(vins_estimator_test_normal_equations test/test_normal_equations.cc
    LIBRARIES vins_estimator_core)
  vins_add_gtest(vins_estimator_test_dense_cholesky test/test_dense_cholesky.cc
    LIBRARIES vins_estimator_core)
  vins_add_gtest(vins_estimator_test_lens_resolution test/test_lens_resolution.cc
    LIBRARIES vins_estimator_core)
  vins_add_gtest(vins_estimator_test_odometry_covariance test/test_odometry_covariance.cc
    LIBRARIES vins_estimator_core)
  vins_add_gtest(vins_estimator_test_pose_manifold test/test_pose_manifold.cc
    LIBRARIES vins_estimator_core)
  vins_add_gtest(vins_estimator_test_projection_factors test/test_projection_factors.cc
    LIBRARIES vins_estimator_core)
  vins_add_gtest(vins_estimator_test_rest_start_pose test/test_rest_start_pose.cc
    LIBRARIES vins_estimator_core)
  vins_add_gtest(vins_estimator_test_result_writer test/test_result_writer.cc
    LIBRARIES vins_estimator_core)
  vins_add_gtest(vins_estimator_test_schur_dogleg_solver test/test_schur_dogleg_solver.cc
    LIBRARIES vins_estimator_core)
  vins_add_gtest(vins_estimator_test_sfm_trail test/test_sfm_trail.cc
    LIBRARIES vins_estimator_core)
  vins_add_gtest(vins_estimator_test_standstill test/test_standstill.cc
    LIBRARIES vins_estimator_core)
  vins_add_gtest(vins_estimator_test_distance_prior test/test_distance_prior.cc
    LIBRARIES vins_estimator_core)
  # WindowProblem (both window solvers behind one interface) is a private header.
  target_include_directories(vins_estimator_test_schur_dogleg_solver PRIVATE src)

  # ROS side (test/node/): message conversion, markers and the offline runner's statistics.
  vins_add_gtest(vins_estimator_test_message_conversion test/node/test_message_conversion.cc
    LIBRARIES vins_estimator_ros)
  vins_add_gtest(vins_estimator_test_markers test/node/test_markers.cc
    LIBRARIES vins_estimator_ros)
  vins_add_gtest(vins_estimator_test_run_statistics test/node/test_run_statistics.cc
    LIBRARIES vins_estimator_offline)
  vins_add_gtest(vins_estimator_test_bounded_queue test/node/test_bounded_queue.cc
    LIBRARIES vins_estimator_offline)
  target_include_directories(vins_estimator_test_bounded_queue PRIVATE src)  # a private header
  vins_add_gtest(vins_estimator_test_command_line test/node/test_command_line.cc
    LIBRARIES vins_estimator_offline)

  # rostests of launch/euroc.launch (+ the offline runner) and of bad input, on the short
  # simulated bag (generated into the build folder on first use: support_files/test_utils/short_bag.py). They run
  # the real EuRoC config with output_path redirected into the build folder.
  find_package(rostest REQUIRED)
  set(VINS_ROSTEST_DIR ${CMAKE_CURRENT_BINARY_DIR}/rostest)
  set(_vins_euroc_config ${VINS_REPO_DIR}/config/euroc/euroc_config.yaml)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${_vins_euroc_config})
  file(READ ${_vins_euroc_config} _vins_euroc_config_text)
  set(_vins_rep105_config ${VINS_REPO_DIR}/config/euroc/euroc_rep105_config.yaml)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${_vins_rep105_config})
  file(READ ${_vins_rep105_config} _vins_rep105_config_text)
  foreach(rostest_name euroc_launch bad_input fault_suite rep105_launch)
    set(_vins_source_text "${_vins_euroc_config_text}")
    if(rostest_name STREQUAL "rep105_launch")
      set(_vins_source_text "${_vins_rep105_config_text}")
    endif()
    string(REGEX REPLACE "output_path: *\"[^\"]*\""
      "output_path: \"${VINS_ROSTEST_DIR}/${rostest_name}_output/\""
      _vins_rostest_config_text "${_vins_source_text}")
    # euroc.launch starts the pose graph too: it saves its graph on exit.
    string(REGEX REPLACE "pose_graph_save_path: *\"[^\"]*\""
      "pose_graph_save_path: \"${VINS_ROSTEST_DIR}/${rostest_name}_output/pose_graph/\""
      _vins_rostest_config_text "${_vins_rostest_config_text}")
    file(WRITE ${VINS_ROSTEST_DIR}/${rostest_name}_config.yaml "${_vins_rostest_config_text}")
  endforeach()
  # One argument only (catkin names the test target after its arguments): the folder with the
  # configs and the checkers' settings.
  file(WRITE ${VINS_ROSTEST_DIR}/settings.yaml
    "work_dir: \"${VINS_ROSTEST_DIR}\"\n"
    "python: \"${VINS_PYTHON}\"\n"
    "repo_dir: \"${VINS_REPO_DIR}\"\n"
    "offline_exe: \"${CATKIN_DEVEL_PREFIX}/lib/vins_estimator/vins_offline\"\n")
  add_rostest(test/euroc_launch.test ARGS dir:=${VINS_ROSTEST_DIR}
    DEPENDENCIES vins_estimator_node vins_offline feature_tracker_node)
  # launch/euroc_rep105.launch: the frames of a REP 105 tf tree (map -> odom -> base_link).
  add_rostest(test/rep105_launch.test ARGS dir:=${VINS_ROSTEST_DIR}
    DEPENDENCIES vins_estimator_node feature_tracker_node pose_graph_node)
  add_rostest(test/bad_input.test ARGS dir:=${VINS_ROSTEST_DIR}
    DEPENDENCIES vins_estimator_node feature_tracker_node)
  # The fault-injection suite through euroc.launch at 1x (~8 min: 19 bags of 20 s).
  add_rostest(test/fault_suite.test ARGS dir:=${VINS_ROSTEST_DIR}
    DEPENDENCIES vins_estimator_node feature_tracker_node pose_graph_node)
  # launch/tum_vi.launch (fisheye, generated mask) on a short simulated fisheye bag.
  set(_vins_tum_vi_config ${VINS_REPO_DIR}/config/tum_vi/tum_vi_config.yaml)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${_vins_tum_vi_config})
  file(READ ${_vins_tum_vi_config} _vins_tum_vi_config_text)
  string(REGEX REPLACE "output_path: *\"[^\"]*\""
    "output_path: \"${VINS_ROSTEST_DIR}/tum_vi_launch_output/\""
    _vins_tum_vi_config_text "${_vins_tum_vi_config_text}")
  string(REGEX REPLACE "pose_graph_save_path: *\"[^\"]*\""
    "pose_graph_save_path: \"${VINS_ROSTEST_DIR}/tum_vi_launch_output/pose_graph/\""
    _vins_tum_vi_config_text "${_vins_tum_vi_config_text}")
  file(WRITE ${VINS_ROSTEST_DIR}/tum_vi_launch_config.yaml "${_vins_tum_vi_config_text}")
  add_rostest(test/tum_vi_launch.test ARGS dir:=${VINS_ROSTEST_DIR}
    DEPENDENCIES vins_estimator_node feature_tracker_node pose_graph_node)
endif()
