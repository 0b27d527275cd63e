# Whole-system tests of the repository's tools. Python tests run from the project venv
# (vins_add_pytest, support_files/cmake/vins_testing.cmake).

# EuRoC-format data simulator (support_files/vins_sim).
vins_add_pytest(sim_trajectory_imu python/test_sim_trajectory_imu.py)
vins_add_pytest(sim_rendering python/test_sim_rendering.py)
vins_add_pytest(sim_outputs python/test_sim_outputs.py)
vins_add_pytest(sim_wide_cameras python/test_sim_wide_cameras.py)
vins_add_pytest(sim_shared_scene python/test_sim_shared_scene.py)
vins_add_pytest(sim_hard_images python/test_sim_hard_images.py)

# The shipped configs and the launch files that name them.
vins_add_pytest(configs python/test_configs.py)

# run_tests.sh's result counter: skipped tests fail the run and are listed with their reason.
vins_add_pytest(count_test_results python/test_count_test_results.py)

# Static initialization end to end: a bag that starts at rest through vins_offline.
vins_add_pytest(static_initialization python/test_static_initialization.py)

# A start in flight that accelerates little, end to end: the alignment over earlier attempts'
# frames (vins_estimator SfmTrail) through vins_offline.
vins_add_pytest(initialization_trail python/test_initialization_trail.py)

# score_initialization.py (time to first pose, scale and gravity error of an initialization) on a
# synthetic log with a known answer.
vins_add_pytest(score_initialization python/test_score_initialization.py)

# imu_vs_ground_truth.py (dead reckoning of a real IMU from its ground truth's state) on streams
# with a known answer.
vins_add_pytest(imu_vs_ground_truth python/test_imu_vs_ground_truth.py)

# measure_latency.py's statistics (image -> odometry, IMU -> imu_propagate, matched by stamp) on
# arrivals with a known answer, and pipeline_launch.py's config redirection.
vins_add_pytest(measure_latency python/test_measure_latency.py)

# The install space: the copy step of `catkin_make install` into a folder of the build tree, then
# euroc.launch + vins_rviz.launch from there (clean environment, private roscore, Xvfb) on the
# short simulated bag of the estimator's rostests (same folder, so it is simulated once).
set(_install_space_dir ${CMAKE_CURRENT_BINARY_DIR}/install_space)
get_filename_component(_install_space_bag_dir
  ${CMAKE_CURRENT_BINARY_DIR}/../vins_estimator/rostest/data ABSOLUTE)
file(WRITE ${_install_space_dir}/settings.json
  "{\"work_dir\": \"${_install_space_dir}\", \"bag_dir\": \"${_install_space_bag_dir}\",\n"
  " \"python\": \"${VINS_PYTHON}\", \"repo_dir\": \"${VINS_REPO_DIR}\",\n"
  " \"cmake\": \"${CMAKE_COMMAND}\", \"build_dir\": \"${CMAKE_BINARY_DIR}\",\n"
  " \"install_prefix\": \"${CMAKE_INSTALL_PREFIX}\"}\n")
set(_install_space_xunit "pytest-install_space.xml")
catkin_run_tests_target(pytest install_space ${_install_space_xunit}
  COMMAND "VINS_INSTALL_SPACE_TEST_SETTINGS=\"${_install_space_dir}/settings.json\" \"${VINS_PYTHON}\" -m pytest -s -v -p no:cacheprovider \"${CMAKE_CURRENT_SOURCE_DIR}/install_space/test_install_space.py\" --junitxml=\"${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/${_install_space_xunit}\""
  DEPENDENCIES feature_tracker_node vins_estimator_node vins_offline pose_graph_node
    pose_graph_offline benchmark_publisher
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
