cmake_minimum_required(VERSION 3.16)
project(camera_model)

find_package(catkin REQUIRED)
find_package(Eigen3 REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc calib3d)

catkin_package(
  INCLUDE_DIRS include ${EIGEN3_INCLUDE_DIR}
  LIBRARIES camera_model
  DEPENDS OpenCV
)

# ROS-free core library.
add_library(camera_model
  src/config_file.cc
  src/model_type.cc
  src/radtan_distortion.cc
  src/pinhole_camera.cc
  src/kannala_brandt_camera.cc
  src/mei_camera.cc
  src/scaramuzza_camera.cc
  src/camera_factory.cc
)
target_include_directories(camera_model PUBLIC include ${EIGEN3_INCLUDE_DIR} ${OpenCV_INCLUDE_DIRS})
target_link_libraries(camera_model PUBLIC ${OpenCV_LIBS})

install(TARGETS camera_model
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY include/camera_model/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})

# Timing of the per-feature calls (a benchmark, not a test; figures in docs/benchmarks.md).
add_executable(camera_model_benchmark_camera_models benchmark/benchmark_camera_models.cc)
target_link_libraries(camera_model_benchmark_camera_models camera_model)
target_compile_definitions(camera_model_benchmark_camera_models PRIVATE
  VINS_REPO_DIR="${VINS_REPO_DIR}")
set_target_properties(camera_model_benchmark_camera_models PROPERTIES
  RUNTIME_OUTPUT_DIRECTORY ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_BIN_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  vins_add_gtest(camera_model_test_config_file test/test_config_file.cc LIBRARIES camera_model)
  vins_add_gtest(camera_model_test_pinhole_camera test/test_pinhole_camera.cc
    LIBRARIES camera_model)
  vins_add_gtest(camera_model_test_kannala_brandt_camera test/test_kannala_brandt_camera.cc
    LIBRARIES camera_model)
  vins_add_gtest(camera_model_test_mei_camera test/test_mei_camera.cc
    LIBRARIES camera_model)
  vins_add_gtest(camera_model_test_scaramuzza_camera test/test_scaramuzza_camera.cc
    LIBRARIES camera_model)
  vins_add_gtest(camera_model_test_allocation_free test/test_allocation_free.cc
    LIBRARIES camera_model)
  vins_add_gtest(camera_model_test_camera_factory test/test_camera_factory.cc
    LIBRARIES camera_model)
endif()
