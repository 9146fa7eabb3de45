# Google Benchmark microbenchmarks; peers (OctoMap) run beside ours in the same binary.
add_executable(pose_microbench
  microbench/map_bench.cpp microbench/raycast_bench.cpp microbench/bench_scans.cpp)
target_include_directories(pose_microbench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pose_microbench PRIVATE pose::engine pose_octomap_peer
                      benchmark::benchmark benchmark::benchmark_main TBB::tbb pose_warnings)
