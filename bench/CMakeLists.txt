# Google Benchmark microbenchmarks; peers (OctoMap) run beside ours in the same binary.
add_executable(pose_microbench
  microbench/map_bench.cpp microbench/raycast_bench.cpp microbench/bench_scans.cpp
  microbench/tsp_bench.cpp microbench/sim_bench.cpp microbench/fusion_bench.cpp
  microbench/posture_bench.cpp microbench/camera_bench.cpp microbench/gain_bench.cpp
  microbench/limit_bench.cpp)
target_include_directories(pose_microbench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pose_microbench PRIVATE pose::engine pose_octomap_peer
                      benchmark::benchmark benchmark::benchmark_main TBB::tbb pose_warnings)

# Tour-solver quality report over TSPLIB instances (folder given on the command line).
add_executable(pose_tsp_quality tsp_quality/tsp_quality.cpp)
target_link_libraries(pose_tsp_quality PRIVATE pose::planning CLI11::CLI11 pose_warnings)

# Planning-service throughput (CastRays through the server vs in-process, the sensor stream).
add_executable(pose_rpc_bench rpc/rpc_bench.cpp microbench/bench_scans.cpp)
target_include_directories(pose_rpc_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pose_rpc_bench PRIVATE pose_server pose_sim_client pose::engine benchmark::benchmark
                      benchmark::benchmark_main pose_warnings)

# The planning server under N robots' streams plus a query client (bounded soak, loopback).
# The driver is a library so that tests/service/load_test.cpp runs it briefly.
add_library(pose_load_driver STATIC load/load_run.cpp load/load_report.cpp load/process_stat.cpp)
target_include_directories(pose_load_driver PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/load)
target_link_libraries(pose_load_driver PUBLIC pose_robot_client PRIVATE pose::sim pose::sensors pose_wire
                      nlohmann_json::nlohmann_json pose_warnings)
add_executable(pose_load load/pose_load.cpp)
target_link_libraries(pose_load PRIVATE pose_load_driver CLI11::CLI11 pose_warnings)
add_dependencies(pose_load pose)
