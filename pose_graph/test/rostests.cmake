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
  "output_path: \"${POSE_GRAPH_ROSTEST_DIR}/launch_output/\"" _pg_config_text "${_pg_config_text}")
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
