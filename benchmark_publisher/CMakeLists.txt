cmake_minimum_required(VERSION 3.16)
project(benchmark_publisher)

find_package(catkin REQUIRED COMPONENTS roscpp nav_msgs geometry_msgs)
find_package(Eigen3 REQUIRED)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES benchmark_publisher_core
  CATKIN_DEPENDS roscpp nav_msgs geometry_msgs
)

# ROS-free core: ground-truth files, time lookup, frame alignment, the odometry follower.
add_library(benchmark_publisher_core
  src/ground_truth_loader.cc
  src/ground_truth_trajectory.cc
  src/frame_alignment.cc
  src/aligned_ground_truth_tracker.cc
  src/benchmark_parameters.cc
)
target_include_directories(benchmark_publisher_core PUBLIC include ${EIGEN3_INCLUDE_DIR})
target_link_libraries(benchmark_publisher_core PUBLIC camera_model)

# Thin roscpp node (message conversion only).
add_executable(benchmark_publisher src/node/benchmark_publisher_node.cc)
target_include_directories(benchmark_publisher PRIVATE ${catkin_INCLUDE_DIRS})
target_link_libraries(benchmark_publisher benchmark_publisher_core ${catkin_LIBRARIES})
add_dependencies(benchmark_publisher ${catkin_EXPORTED_TARGETS})

install(TARGETS benchmark_publisher_core benchmark_publisher
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY include/benchmark_publisher/
  DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
install(DIRECTORY launch config DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  vins_add_gtest(benchmark_publisher_test_ground_truth_loader test/test_ground_truth_loader.cc
    LIBRARIES benchmark_publisher_core)
  vins_add_gtest(benchmark_publisher_test_ground_truth_trajectory
    test/test_ground_truth_trajectory.cc LIBRARIES benchmark_publisher_core)
  vins_add_gtest(benchmark_publisher_test_frame_alignment test/test_frame_alignment.cc
    LIBRARIES benchmark_publisher_core)
  vins_add_gtest(benchmark_publisher_test_aligned_ground_truth_tracker
    test/test_aligned_ground_truth_tracker.cc LIBRARIES benchmark_publisher_core)
  vins_add_gtest(benchmark_publisher_test_benchmark_parameters test/test_benchmark_parameters.cc
    LIBRARIES benchmark_publisher_core)

  find_package(rostest REQUIRED)
  add_rostest(test/publish_path.test DEPENDENCIES benchmark_publisher)

  # The trajectory evaluation tools of support_files/ (pytest, run from the project venv).
  vins_add_pytest(evaluation ${CMAKE_CURRENT_SOURCE_DIR}/../support_files/evaluation/tests)
endif()
