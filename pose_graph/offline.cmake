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

if(CATKIN_ENABLE_TESTING)
  vins_add_gtest(pose_graph_test_keyframe_from_estimator
    test/offline/test_keyframe_from_estimator.cc LIBRARIES pose_graph_offline_runner)
  target_include_directories(pose_graph_test_keyframe_from_estimator PRIVATE src)  # private headers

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
endif()
