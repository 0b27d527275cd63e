# Top level of the VINS-Mono reimplementation.
#
# The repository root is itself a catkin package ("vins_mono") so that a plain clone into a
# workspace's src/ builds: catkin's crawler stops at this package.xml, so this file adds the five
# nested packages itself, in dependency order, exactly as catkin_workspace() would. An env hook
# puts the nested package folders on ROS_PACKAGE_PATH so rospack/roslaunch find them by name.
cmake_minimum_required(VERSION 3.16)
project(vins_mono)

if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
add_compile_options(-Wall -Wextra -Wno-unused-parameter)

# Real EuRoC material used by tests and benchmarks (see ../shared/data/README.md).
# The checkout may be reached through a link (.ws/src/vins_mono): resolve it before going up.
get_filename_component(_vins_real_source_dir "${CMAKE_CURRENT_SOURCE_DIR}" REALPATH)
if(NOT VINS_SHARED_DATA_DIR OR NOT EXISTS "${VINS_SHARED_DATA_DIR}")
  set(VINS_SHARED_DATA_DIR "${_vins_real_source_dir}/../shared/data" CACHE PATH
      "Folder with euroc_gt/ and euroc_v101_micro/ (tests that need it skip when absent)" FORCE)
endif()
get_filename_component(VINS_SHARED_DATA_DIR "${VINS_SHARED_DATA_DIR}" ABSOLUTE)

set(VINS_REPO_DIR "${CMAKE_CURRENT_SOURCE_DIR}")
include(${CMAKE_CURRENT_SOURCE_DIR}/support_files/cmake/vins_testing.cmake)

find_package(catkin REQUIRED)

catkin_add_env_hooks(50.vins_mono_nested_packages SHELLS sh
  DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/support_files/env-hooks)

catkin_package()

# Install space: what the nodes read at run time lives in share/vins_mono/ with the repository's
# layout (config/, support_files/brief_k10L4.bin), so `$(find vins_mono)` in the launch files and
# the nodes' vins_folder name the same files in the source tree and in an install space.
install(DIRECTORY config DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
install(FILES support_files/brief_k10L4.bin
  DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION}/support_files)
install(FILES LICENSE DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

# Dependency order: camera_model is used by all, the estimator by the pose graph.
set(VINS_NESTED_PACKAGES camera_model feature_tracker vins_estimator pose_graph benchmark_publisher)
# catkin_package() above left this package's manifest variables in scope; each nested package must
# parse its own package.xml, as it would when added by catkin_workspace().
unset(_CATKIN_CURRENT_PACKAGE)
foreach(nested ${VINS_NESTED_PACKAGES})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${nested}/CMakeLists.txt)
    message(STATUS "vins_mono: adding nested package '${nested}'")
    add_subdirectory(${nested})
  endif()
endforeach()

# Whole-system tests (launch files on simulated bags, tools of support_files/).
if(CATKIN_ENABLE_TESTING AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/test/CMakeLists.txt)
  add_subdirectory(test)
endif()
