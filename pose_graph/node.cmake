# ROS side of the pose graph: message conversion (pose_graph_ros, private headers in src/node/)
# and the node `pose_graph_node` (the original's executable name).
find_package(Threads REQUIRED)
add_library(pose_graph_ros src/node/message_conversion.cc)
target_include_directories(pose_graph_ros PRIVATE src)
target_include_directories(pose_graph_ros SYSTEM PUBLIC ${catkin_INCLUDE_DIRS})
target_link_libraries(pose_graph_ros PUBLIC pose_graph_core vins_estimator_ros ${catkin_LIBRARIES})
add_dependencies(pose_graph_ros ${catkin_EXPORTED_TARGETS})

add_executable(pose_graph_node src/node/pose_graph_node.cc)
target_include_directories(pose_graph_node PRIVATE src)
target_link_libraries(pose_graph_node pose_graph_ros Threads::Threads)
add_dependencies(pose_graph_node ${${PROJECT_NAME}_EXPORTED_TARGETS})  # srv/ headers

if(CATKIN_ENABLE_TESTING)
  vins_add_gtest(pose_graph_test_message_conversion test/node/test_message_conversion.cc
    LIBRARIES pose_graph_ros)
  target_include_directories(pose_graph_test_message_conversion PRIVATE src)  # private headers
endif()
