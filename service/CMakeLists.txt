# The `pose` command line: local verbs now, the gRPC server (`pose serve`) later.
add_executable(pose cli/main.cpp cli/demo_command.cpp cli/tsp_command.cpp
               cli/sim_command.cpp cli/bench_command.cpp)
target_include_directories(pose PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pose PRIVATE pose::engine CLI11::CLI11 opencv_imgcodecs nlohmann_json::nlohmann_json pose_warnings)
# `pose bench` reads the paper's numbers and runs the report script from the source tree.
target_compile_definitions(pose PRIVATE POSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
install(TARGETS pose RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
