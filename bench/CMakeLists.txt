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
