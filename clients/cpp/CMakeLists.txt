# pose_client: the robot-side client library (RobotClient) and its adapters for the
# simulator (RemoteTour) and for recorded frame folders.
add_library(pose_client STATIC src/robot_client.cpp src/sim_robot.cpp src/server_process.cpp)
target_include_directories(pose_client PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(pose_client PUBLIC pose_wire pose::methods gRPC::grpc++ PRIVATE pose_warnings)
