cmake_minimum_required(VERSION 3.16)
project(pose_graph)

find_package(catkin REQUIRED COMPONENTS
  roscpp std_msgs std_srvs sensor_msgs nav_msgs geometry_msgs visualization_msgs cv_bridge
  tf2_ros camera_model vins_estimator message_generation)
find_package(Ceres REQUIRED)
find_package(Eigen3 REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc features2d calib3d imgcodecs)
find_package(Threads REQUIRED)

# The node's map services (~save_map, ~load_map; ~reset is std_srvs/Trigger).
add_service_files(FILES SaveMap.srv LoadMap.srv)
generate_messages(DEPENDENCIES std_msgs)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES pose_graph_core
  CATKIN_DEPENDS roscpp std_msgs std_srvs sensor_msgs nav_msgs geometry_msgs visualization_msgs
    cv_bridge tf2_ros camera_model vins_estimator message_runtime
)

# ---------------------------------------------------------------------------------------------
# ROS-free core library (plain C++17 + Eigen/Ceres/OpenCV):
#   src/place_recognition/  BRIEF, vocabulary, bag-of-words database, loop candidate verification
#   src/graph/              keyframes, the 4-DOF pose graph and its optimization, drift correction
#   src/*.cc                parameters and what ties the two together
# Code that needs ROS goes to src/node/ (not part of the core).
add_library(pose_graph_core
  src/bow_loop_source.cc
  src/loop_closure.cc
  src/pose_graph_params.cc
  src/graph/background_optimizer.cc
  src/graph/pose_graph.cc
  src/graph/pose_graph_files.cc
  src/graph/pose_graph_optimize.cc
  src/place_recognition/binary_vocabulary.cc
  src/place_recognition/bow_database.cc
  src/place_recognition/brief_descriptor.cc
  src/place_recognition/fast_corners.cc
  src/place_recognition/loop_detector.cc
  src/place_recognition/loop_verification.cc
  src/place_recognition/place_keyframe_store.cc
  src/place_recognition/vocabulary_training.cc
)
target_include_directories(pose_graph_core PUBLIC include ${EIGEN3_INCLUDE_DIR})
target_link_libraries(pose_graph_core PUBLIC camera_model Ceres::ceres ${OpenCV_LIBS})

# ---------------------------------------------------------------------------------------------
# ROS side of the pose graph: message conversion (pose_graph_ros, private headers in src/node/)
# and the node `pose_graph_node` (the original's executable name).
add_library(pose_graph_ros src/node/message_conversion.cc)
target_include_directories(pose_graph_ros PRIVATE src)
target_include_directories(pose_graph_ros SYSTEM PUBLIC ${catkin_INCLUDE_DIRS})
target_link_libraries(pose_graph_ros PUBLIC pose_graph_core vins_estimator_ros ${catkin_LIBRARIES})
add_dependencies(pose_graph_ros ${catkin_EXPORTED_TARGETS})

add_executable(pose_graph_node src/node/pose_graph_node.cc)
target_include_directories(pose_graph_node PRIVATE src)
target_link_libraries(pose_graph_node pose_graph_ros Threads::Threads)
add_dependencies(pose_graph_node ${${PROJECT_NAME}_EXPORTED_TARGETS})  # srv/ headers

# Offline loop closure: pose_graph_offline runs vins_estimator's bag runner (tracker + estimator,
# no roscore) and feeds every keyframe synchronously to the pose graph (src/offline/), through
# vins_estimator's public offline API (include/vins_estimator/offline/, ros_io/).
add_library(pose_graph_offline_runner
  src/offline/keyframe_from_estimator.cc
  src/offline/offline_pose_graph.cc
)
target_include_directories(pose_graph_offline_runner PRIVATE src)
target_link_libraries(pose_graph_offline_runner PUBLIC pose_graph_ros vins_estimator_offline)

add_executable(pose_graph_offline src/offline/pose_graph_offline.cc)
target_include_directories(pose_graph_offline PRIVATE src)
target_link_libraries(pose_graph_offline pose_graph_offline_runner)

# Install space: the node, the offline runner and the shared libraries they load, public headers
# (the vocabulary support_files/brief_k10L4.bin is installed by the root package vins_mono).
install(TARGETS pose_graph_core pose_graph_ros pose_graph_offline_runner
    pose_graph_node pose_graph_offline
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY include/pose_graph/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})

# Tools: vocabulary training, and the loop detector's verified loops scored against true poses.
add_executable(pose_graph_train_vocabulary tools/train_vocabulary.cc)
target_link_libraries(pose_graph_train_vocabulary pose_graph_core)
target_compile_definitions(pose_graph_train_vocabulary PRIVATE VINS_REPO_DIR="${VINS_REPO_DIR}")
add_executable(pose_graph_evaluate_loop_detection tools/evaluate_loop_detection.cc)
target_link_libraries(pose_graph_evaluate_loop_detection pose_graph_core)
target_compile_definitions(pose_graph_evaluate_loop_detection PRIVATE
  VINS_REPO_DIR="${VINS_REPO_DIR}")

# Test helpers (header-only, test/*.h: drifting trajectories, place-recognition test data): code
# outside test/ (the benchmarks) reaches them through this target only.
add_library(pose_graph_test_utils INTERFACE)
target_include_directories(pose_graph_test_utils INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/test)
target_link_libraries(pose_graph_test_utils INTERFACE pose_graph_core)

# Benchmarks (not tests; figures go to docs/benchmarks.md). They read the real EuRoC images and
# the committed vocabulary, as the tests do.
add_executable(pose_graph_benchmark_loop_detector benchmark/benchmark_loop_detector.cc)
target_link_libraries(pose_graph_benchmark_loop_detector pose_graph_test_utils)
target_compile_definitions(pose_graph_benchmark_loop_detector PRIVATE
  VINS_SHARED_DATA_DIR="${VINS_SHARED_DATA_DIR}" VINS_REPO_DIR="${VINS_REPO_DIR}")
add_executable(pose_graph_benchmark_pose_graph benchmark/benchmark_pose_graph.cc)
target_link_libraries(pose_graph_benchmark_pose_graph pose_graph_test_utils)
target_compile_definitions(pose_graph_benchmark_pose_graph PRIVATE
  VINS_SHARED_DATA_DIR="${VINS_SHARED_DATA_DIR}" VINS_REPO_DIR="${VINS_REPO_DIR}")

# ---------------------------------------------------------------------------------------------
# Tests: one gtest binary pose_graph_test_<name> per test/test_<name>.cc.
if(CATKIN_ENABLE_TESTING)
  vins_add_gtest(pose_graph_test_background_optimizer test/test_background_optimizer.cc
    LIBRARIES pose_graph_core)
  vins_add_gtest(pose_graph_test_bow_database test/test_bow_database.cc LIBRARIES pose_graph_core)
  vins_add_gtest(pose_graph_test_bow_loop_source test/test_bow_loop_source.cc
    LIBRARIES pose_graph_core)
  vins_add_gtest(pose_graph_test_brief_descriptor test/test_brief_descriptor.cc
    LIBRARIES pose_graph_core)
  vins_add_gtest(pose_graph_test_four_dof_factors test/test_four_dof_factors.cc
    LIBRARIES pose_graph_core)
  vins_add_gtest(pose_graph_test_loop_closure test/test_loop_closure.cc LIBRARIES pose_graph_core)
  vins_add_gtest(pose_graph_test_loop_detector test/test_loop_detector.cc LIBRARIES pose_graph_core)
  vins_add_gtest(pose_graph_test_loop_verification test/test_loop_verification.cc
    LIBRARIES pose_graph_core)
  vins_add_gtest(pose_graph_test_pose_graph test/test_pose_graph.cc LIBRARIES pose_graph_core)
  vins_add_gtest(pose_graph_test_pose_graph_files test/test_pose_graph_files.cc
    LIBRARIES pose_graph_core)
  vins_add_gtest(pose_graph_test_pose_graph_params test/test_pose_graph_params.cc
    LIBRARIES pose_graph_core)
  vins_add_gtest(pose_graph_test_vocabulary test/test_vocabulary.cc LIBRARIES pose_graph_core)

  # ROS side (test/node/) and the offline runner (test/offline/); private headers of src/.
  vins_add_gtest(pose_graph_test_message_conversion test/node/test_message_conversion.cc
    LIBRARIES pose_graph_ros)
  target_include_directories(pose_graph_test_message_conversion PRIVATE src)
  vins_add_gtest(pose_graph_test_keyframe_from_estimator
    test/offline/test_keyframe_from_estimator.cc LIBRARIES pose_graph_offline_runner)
  target_include_directories(pose_graph_test_keyframe_from_estimator PRIVATE src)

  # Whole runs on the estimator's short simulated bag (test/offline/test_pose_graph_offline.py):
  # the EuRoC config with output_path and pose_graph_save_path redirected into the build folder,
  # once as is and once with loop_closure 0; the settings reach pytest through one variable.
  set(_pgo_dir ${CMAKE_CURRENT_BINARY_DIR}/offline_test)
  set(_pgo_euroc_config ${VINS_REPO_DIR}/config/euroc/euroc_config.yaml)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${_pgo_euroc_config})
  file(READ ${_pgo_euroc_config} _pgo_text)
  string(REGEX REPLACE "output_path: *\"[^\"]*\"" "output_path: \"${_pgo_dir}/config_output/\""
    _pgo_text "${_pgo_text}")
  string(REGEX REPLACE "pose_graph_save_path: *\"[^\"]*\""
    "pose_graph_save_path: \"${_pgo_dir}/config_output/pose_graph/\"" _pgo_text "${_pgo_text}")
  file(WRITE ${_pgo_dir}/loop_config.yaml "${_pgo_text}")
  string(REGEX REPLACE "\nloop_closure: *1" "\nloop_closure: 0" _pgo_no_loop_text "${_pgo_text}")
  file(WRITE ${_pgo_dir}/no_loop_config.yaml "${_pgo_no_loop_text}")
  get_filename_component(_pgo_bag_dir ${CMAKE_CURRENT_BINARY_DIR}/../vins_estimator/rostest/data
    ABSOLUTE)
  file(WRITE ${_pgo_dir}/settings.json
    "{\"work_dir\": \"${_pgo_dir}\", \"bag_dir\": \"${_pgo_bag_dir}\",\n"
    " \"python\": \"${VINS_PYTHON}\", \"repo_dir\": \"${VINS_REPO_DIR}\",\n"
    " \"exe\": \"${CATKIN_DEVEL_PREFIX}/lib/pose_graph/pose_graph_offline\"}\n")
  set(_pgo_xunit "pytest-pose_graph_offline.xml")
  catkin_run_tests_target(pytest pose_graph_offline ${_pgo_xunit}
    COMMAND "POSE_GRAPH_OFFLINE_TEST_SETTINGS=\"${_pgo_dir}/settings.json\" \"${VINS_PYTHON}\" -m pytest -s -v -p no:cacheprovider \"${CMAKE_CURRENT_SOURCE_DIR}/test/offline/test_pose_graph_offline.py\" --junitxml=\"${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/${_pgo_xunit}\""
    DEPENDENCIES pose_graph_offline vins_offline
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})

  # Relocalization into a saved map: two 25 s sessions in one simulated room
  # (test/offline/test_relocalization.py, support_files/scripts/measure_relocalization.py).
  set(_pgr_xunit "pytest-pose_graph_relocalization.xml")
  catkin_run_tests_target(pytest pose_graph_relocalization ${_pgr_xunit}
    COMMAND "POSE_GRAPH_OFFLINE_TEST_SETTINGS=\"${_pgo_dir}/settings.json\" \"${VINS_PYTHON}\" -m pytest -s -v -p no:cacheprovider \"${CMAKE_CURRENT_SOURCE_DIR}/test/offline/test_relocalization.py\" --junitxml=\"${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/${_pgr_xunit}\""
    DEPENDENCIES pose_graph_offline
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})

  # rostest of vins_estimator/launch/euroc.launch with the pose graph on the estimator's short
  # simulated bag (generated once, shared with the estimator's rostests: short_bag.py). The EuRoC
  # config is used with output_path and pose_graph_save_path redirected into the build folder and
  # the map autosave every 2 s.
  find_package(rostest REQUIRED)
  set(POSE_GRAPH_ROSTEST_DIR ${CMAKE_CURRENT_BINARY_DIR}/rostest)
  set(_pg_euroc_config ${VINS_REPO_DIR}/config/euroc/euroc_config.yaml)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${_pg_euroc_config})
  file(READ ${_pg_euroc_config} _pg_config_text)
  string(REGEX REPLACE "output_path: *\"[^\"]*\""
    "output_path: \"${POSE_GRAPH_ROSTEST_DIR}/launch_output/\""
    _pg_config_text "${_pg_config_text}")
  string(REGEX REPLACE "pose_graph_save_path: *\"[^\"]*\""
    "pose_graph_save_path: \"${POSE_GRAPH_ROSTEST_DIR}/launch_output/pose_graph/\""
    _pg_config_text "${_pg_config_text}")
  # The optional autosave on (pose_graph_services_check.py checks the map it writes).
  string(APPEND _pg_config_text "\npose_graph_autosave_period: 2\n")
  file(WRITE ${POSE_GRAPH_ROSTEST_DIR}/pose_graph_launch_config.yaml "${_pg_config_text}")
  # The bag folder of the estimator's rostests (same build tree), so the bag is simulated once.
  get_filename_component(_pg_bag_dir ${CMAKE_CURRENT_BINARY_DIR}/../vins_estimator/rostest/data
    ABSOLUTE)
  file(WRITE ${POSE_GRAPH_ROSTEST_DIR}/settings.yaml
    "work_dir: \"${POSE_GRAPH_ROSTEST_DIR}\"\n"
    "bag_dir: \"${_pg_bag_dir}\"\n"
    "python: \"${VINS_PYTHON}\"\n"
    "repo_dir: \"${VINS_REPO_DIR}\"\n")
  add_rostest(test/pose_graph_launch.test ARGS dir:=${POSE_GRAPH_ROSTEST_DIR}
    DEPENDENCIES pose_graph_node vins_estimator_node feature_tracker_node)
endif()
