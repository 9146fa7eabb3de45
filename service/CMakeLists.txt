# pose_wire: engine types <-> pose.v1 messages (shared by the server and the clients).
# Converts only the robot vocabulary (pose::robot) and plain geometry; no simulator inside.
add_library(pose_wire STATIC wire/wire.cpp)
target_include_directories(pose_wire PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>)
target_link_libraries(pose_wire PUBLIC pose::proto pose::robot opencv_core
                      PRIVATE opencv_imgcodecs $<BUILD_INTERFACE:pose_warnings>)

# pose_server: the planning server (`pose serve`): gRPC callback services over engine sessions.
add_library(pose_server STATIC server/planning_session.cpp server/session_settings.cpp server/frame_waiters.cpp
            server/server_state.cpp
            server/session_services.cpp server/query_services.cpp server/planning_server.cpp)
target_include_directories(pose_server PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pose_server
  PUBLIC pose_wire pose::methods pose::mapping pose::record gRPC::grpc++ nlohmann_json::nlohmann_json
  PRIVATE gRPC::grpc++_reflection pose_warnings)

# The `pose` command line: local verbs, the server (`pose serve`) and the robot (`pose robot`).
add_executable(pose cli/main.cpp cli/demo_command.cpp cli/tsp_command.cpp cli/bench_local.cpp
               cli/bench_slurm.cpp cli/bench_slurm_script.cpp cli/bench_backend_options.cpp
               cli/sim_command.cpp cli/bench_command.cpp cli/serve_command.cpp)
target_include_directories(pose PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pose PRIVATE pose::engine pose_server pose_sim_client CLI11::CLI11 opencv_imgcodecs
                      nlohmann_json::nlohmann_json pose_warnings)
# `pose bench` reads the paper's numbers and runs the report script from the source tree.
target_compile_definitions(pose PRIVATE POSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
install(TARGETS pose RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
