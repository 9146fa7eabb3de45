# pose_robot_client (pose::robot_client): the robot-side library — RobotClient, recordings
# and replay, ServerProcess. Links only the wire contract, gRPC and OpenCV's codecs: a robot
# program gets no PCL, CGAL, Assimp or Embree from it.
add_library(pose_robot_client STATIC src/robot_client.cpp src/recording.cpp src/server_process.cpp)
add_library(pose::robot_client ALIAS pose_robot_client)
target_include_directories(pose_robot_client PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(pose_robot_client PUBLIC pose::proto pose::core gRPC::grpc++
                      PRIVATE pose_wire $<BUILD_INTERFACE:pose_warnings>)
set_target_properties(pose_robot_client PROPERTIES EXPORT_NAME robot_client)

# pose_sim_client (pose::sim_client): the simulator as one robot of the server (RemoteTour,
# the OpenSession request and frames of a simulated mission).
add_library(pose_sim_client STATIC src/sim_robot.cpp)
add_library(pose::sim_client ALIAS pose_sim_client)
target_link_libraries(pose_sim_client PUBLIC pose_robot_client pose::methods PRIVATE pose_wire pose_warnings)
