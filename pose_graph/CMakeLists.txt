cmake_minimum_required(VERSION 3.16)
project(pose_graph)

find_package(catkin REQUIRED COMPONENTS
  roscpp std_msgs std_srvs sensor_msgs nav_msgs geometry_msgs visualization_msgs cv_bridge
  tf2_ros camera_model vins_estimator message_generation)
find_package(Ceres REQUIRED)
find_package(Eigen3 REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc features2d calib3d imgcodecs)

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
file(GLOB POSE_GRAPH_CORE_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/src/place_recognition/*.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/src/graph/*.cc
)
add_library(pose_graph_core ${POSE_GRAPH_CORE_SOURCES})
target_include_directories(pose_graph_core PUBLIC include ${EIGEN3_INCLUDE_DIR})
target_link_libraries(pose_graph_core PUBLIC camera_model Ceres::ceres ${OpenCV_LIBS})

# ---------------------------------------------------------------------------------------------
# ROS side (node, tools that need rosbag) is described in node.cmake once it exists.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/node.cmake)
  include(${CMAKE_CURRENT_SOURCE_DIR}/node.cmake)
endif()
# pose_graph_offline (vins_estimator's bag runner + the pose graph, deterministic).
include(${CMAKE_CURRENT_SOURCE_DIR}/offline.cmake)

# Install space: the node, the offline runner and the shared libraries they load, public headers
# (the vocabulary support_files/brief_k10L4.bin is installed by the root package vins_mono).
install(TARGETS pose_graph_core pose_graph_ros pose_graph_offline_runner
    pose_graph_node pose_graph_offline
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY include/pose_graph/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})

# Tools (vocabulary training etc.): every tools/<name>.cc is one executable pose_graph_<name>.
file(GLOB POSE_GRAPH_TOOLS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tools/*.cc)
foreach(tool_source ${POSE_GRAPH_TOOLS})
  get_filename_component(tool_name ${tool_source} NAME_WE)
  add_executable(pose_graph_${tool_name} ${tool_source})
  target_link_libraries(pose_graph_${tool_name} pose_graph_core)
  target_compile_definitions(pose_graph_${tool_name} PRIVATE VINS_REPO_DIR="${VINS_REPO_DIR}")
endforeach()

# Test helpers (header-only, test/*.h: drifting trajectories, place-recognition test data): code
# outside test/ (the benchmarks) reaches them through this target only.
add_library(pose_graph_test_utils INTERFACE)
target_include_directories(pose_graph_test_utils INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/test)
target_link_libraries(pose_graph_test_utils INTERFACE pose_graph_core)

# Benchmarks (not tests; figures go to docs/benchmarks.md).
file(GLOB POSE_GRAPH_BENCHMARKS CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/benchmark/benchmark_*.cc)
foreach(benchmark_source ${POSE_GRAPH_BENCHMARKS})
  get_filename_component(benchmark_name ${benchmark_source} NAME_WE)
  add_executable(pose_graph_${benchmark_name} ${benchmark_source})
  target_link_libraries(pose_graph_${benchmark_name} pose_graph_test_utils)
  # Benchmarks read the real EuRoC images and the committed vocabulary, as the tests do.
  target_compile_definitions(pose_graph_${benchmark_name} PRIVATE
    VINS_SHARED_DATA_DIR="${VINS_SHARED_DATA_DIR}" VINS_REPO_DIR="${VINS_REPO_DIR}")
endforeach()

# ---------------------------------------------------------------------------------------------
# Tests: every test/test_<name>.cc is one gtest binary pose_graph_test_<name>.
if(CATKIN_ENABLE_TESTING)
  file(GLOB POSE_GRAPH_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test/test_*.cc)
  foreach(test_source ${POSE_GRAPH_TESTS})
    get_filename_component(test_name ${test_source} NAME_WE)
    string(REGEX REPLACE "^test_" "" test_name ${test_name})
    vins_add_gtest(pose_graph_test_${test_name} ${test_source} LIBRARIES pose_graph_core)
  endforeach()
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/test/rostests.cmake)
    include(${CMAKE_CURRENT_SOURCE_DIR}/test/rostests.cmake)
  endif()
endif()
