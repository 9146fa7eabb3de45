# Fuzz harnesses: one per decoder or parser a client, a file or a model can feed (fuzz/README.md).
# Each defines LLVMFuzzerTestOneInput. With POSE_FUZZ (clang) they are libFuzzer binaries with
# ASan + UBSan; otherwise they link a small replay-and-mutate driver (replay_main.cpp), so that
# every build runs them. ctest's pose_fuzz_smoke_<name> runs each a few seconds on its seed
# corpus (fuzz/corpus/<name>); ./pose.sh fuzz [SECONDS] runs the libFuzzer build longer.
set(POSE_FUZZ_HARNESSES
  rpc_requests wire_frame wire_image map_snapshot object_snapshot frame_log robot_store
  scene_yaml tour_file tsplib vlm_reply parameters mcap)
set(POSE_FUZZ_SMOKE_SECONDS 4 CACHE STRING "seconds of each harness in ctest's fuzz smoke")

add_library(pose_fuzz_support INTERFACE)
target_include_directories(pose_fuzz_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/service)

add_custom_target(pose_fuzz_all)
foreach(h IN LISTS POSE_FUZZ_HARNESSES)
  add_executable(pose_fuzz_${h} ${h}_fuzz.cpp)
  target_link_libraries(pose_fuzz_${h} PRIVATE pose_fuzz_support pose_warnings)
  if(POSE_FUZZ)
    target_link_options(pose_fuzz_${h} PRIVATE -fsanitize=fuzzer)
  else()
    target_sources(pose_fuzz_${h} PRIVATE replay_main.cpp)
  endif()
  add_dependencies(pose_fuzz_all pose_fuzz_${h})
  add_test(NAME pose_fuzz_smoke_${h}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_harness.sh $<TARGET_FILE:pose_fuzz_${h}> ${POSE_FUZZ_SMOKE_SECONDS}
                   ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${h} ${CMAKE_CURRENT_BINARY_DIR}/work/${h})
  set_tests_properties(pose_fuzz_smoke_${h} PROPERTIES TIMEOUT 120 LABELS fuzz)
endforeach()

target_link_libraries(pose_fuzz_rpc_requests PRIVATE pose_server)
target_link_libraries(pose_fuzz_wire_frame PRIVATE pose_wire)
target_link_libraries(pose_fuzz_wire_image PRIVATE pose_wire opencv_core)
target_link_libraries(pose_fuzz_map_snapshot PRIVATE pose::map)
target_link_libraries(pose_fuzz_object_snapshot PRIVATE pose::semantic)
target_link_libraries(pose_fuzz_frame_log PRIVATE pose_server)
target_link_libraries(pose_fuzz_robot_store PRIVATE pose_server)
target_link_libraries(pose_fuzz_scene_yaml PRIVATE pose::sim)
target_link_libraries(pose_fuzz_tour_file PRIVATE pose::sim)
target_link_libraries(pose_fuzz_tsplib PRIVATE pose::planning)
target_link_libraries(pose_fuzz_vlm_reply PRIVATE pose::vlm)
target_link_libraries(pose_fuzz_parameters PRIVATE pose::methods)
target_link_libraries(pose_fuzz_mcap PRIVATE pose::record)

# Seeds from the tests' own builders (frames, requests, snapshots, logs): fuzz/corpus is
# regenerated with `build/bin/pose_fuzz_seeds . fuzz/corpus` (text seeds are copied files).
if(NOT POSE_FUZZ)
  add_executable(pose_fuzz_seeds make_seeds.cpp)
  target_include_directories(pose_fuzz_seeds PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_link_libraries(pose_fuzz_seeds PRIVATE pose_server pose::record pose_warnings)
endif()
