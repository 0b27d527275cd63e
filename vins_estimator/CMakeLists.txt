cmake_minimum_required(VERSION 3.16)
project(vins_estimator)

find_package(catkin REQUIRED COMPONENTS
  roscpp std_msgs sensor_msgs nav_msgs geometry_msgs visualization_msgs
  tf2 tf2_ros cv_bridge camera_model rosbag)
find_package(Ceres REQUIRED)
find_package(Eigen3 REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core calib3d)
find_package(Threads REQUIRED)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES vins_estimator_core
  CATKIN_DEPENDS roscpp std_msgs sensor_msgs nav_msgs geometry_msgs visualization_msgs
    tf2 tf2_ros cv_bridge camera_model rosbag
)

# ---------------------------------------------------------------------------------------------
# ROS-free core library (plain C++17 + Eigen/Ceres/OpenCV): every .cc directly in src/,
# src/factor/ and src/initial/. Code that needs ROS goes to src/node/ (not part of the core).
file(GLOB VINS_ESTIMATOR_CORE_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/src/factor/*.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/src/initial/*.cc
)

add_library(vins_estimator_core ${VINS_ESTIMATOR_CORE_SOURCES})
target_include_directories(vins_estimator_core PUBLIC include ${EIGEN3_INCLUDE_DIR})
target_link_libraries(vins_estimator_core PUBLIC camera_model Ceres::ceres ${OpenCV_LIBS})
target_link_libraries(vins_estimator_core PRIVATE Threads::Threads)

# ---------------------------------------------------------------------------------------------
# ROS node (later): add_executable(vins_estimator_node src/node/...) linking vins_estimator_core
# and ${catkin_LIBRARIES}, with target_include_directories(... ${catkin_INCLUDE_DIRS}).

# ---------------------------------------------------------------------------------------------
# Benchmarks (not tests; figures go to docs/benchmarks.md).
file(GLOB VINS_ESTIMATOR_BENCHMARKS CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/benchmark/benchmark_*.cc)
foreach(benchmark_source ${VINS_ESTIMATOR_BENCHMARKS})
  get_filename_component(benchmark_name ${benchmark_source} NAME_WE)
  add_executable(vins_estimator_${benchmark_name} ${benchmark_source})
  target_link_libraries(vins_estimator_${benchmark_name} vins_estimator_core)
endforeach()

# ---------------------------------------------------------------------------------------------
# Tests: every test/test_<name>.cc is one gtest binary vins_estimator_test_<name>.
if(CATKIN_ENABLE_TESTING)
  file(GLOB VINS_ESTIMATOR_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test/test_*.cc)
  foreach(test_source ${VINS_ESTIMATOR_TESTS})
    get_filename_component(test_name ${test_source} NAME_WE)
    string(REGEX REPLACE "^test_" "" test_name ${test_name})
    vins_add_gtest(vins_estimator_test_${test_name} ${test_source}
      LIBRARIES vins_estimator_core)
  endforeach()
endif()
