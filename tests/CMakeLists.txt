# One test executable per module (tests/<module>/*_test.cpp), registered with ctest.
function(pose_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main pose_warnings)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
                       PROPERTIES ENVIRONMENT "POSE_TEST_TMP=${CMAKE_CURRENT_BINARY_DIR}/tmp")
endfunction()

pose_add_test(pose_core_test
  SOURCES core/file_io_test.cpp
  DEPS pose::core pose::map pose::planning pose::sim)
pose_add_test(pose_map_test
  SOURCES map/occupancy_map_test.cpp map/map_snapshot_test.cpp map/block_summary_test.cpp
  DEPS pose::map)
pose_add_test(pose_raycast_test
  SOURCES raycast/ray_walker_test.cpp raycast/scan_inserter_test.cpp
          raycast/ray_queries_test.cpp raycast/mesh_scene_test.cpp raycast/block_walk_test.cpp
          raycast/simd_paths_test.cpp
  DEPS pose::raycast pose::sim)
# The kernels on a scene's map after a mission, on every SIMD path (raycast and planning).
pose_add_test(pose_kernels_scene_test
  SOURCES raycast/scene_parity_test.cpp
  DEPS pose::sim pose::planning)
target_compile_definitions(pose_kernels_scene_test PRIVATE POSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
pose_add_test(pose_octomap_peer_test
  SOURCES raycast/octomap_peer_test.cpp
  DEPS pose::sim pose_octomap_peer)
pose_add_test(pose_sensors_test
  SOURCES sensors/lidar_model_test.cpp sensors/omni_camera_test.cpp sensors/render_parity_test.cpp
  DEPS pose::sensors pose::sim pose::methods opencv_ccalib)
pose_add_test(pose_planning_test
  SOURCES planning/tsp_solver_test.cpp planning/tsplib_test.cpp planning/tsp_lk_test.cpp
          planning/tsp_corpus_test.cpp planning/explore_test.cpp planning/posture_test.cpp
          planning/arrival_posture_test.cpp planning/tour_costs_test.cpp planning/caches_test.cpp
  DEPS pose::planning)
# The tour solver's private parts (reduction, candidates, LK moves) are tested white-box.
# So are the tour solver's and the posture kernel's (its reach clip against the unclipped box).
target_include_directories(pose_planning_test PRIVATE ${PROJECT_SOURCE_DIR}/engine/src/planning/tsp
                           ${PROJECT_SOURCE_DIR}/engine/src/planning)
target_compile_definitions(pose_planning_test PRIVATE
                           POSE_TSP_CORPUS="${PROJECT_SOURCE_DIR}/bench/data/planner_tsp_corpus.txt"
                           POSE_TSP_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/planning/data")
# `pose tsp`: its one-line JSON (a contract: the quality report and outside checks read it),
# and a search told to run without end refused by name.
add_test(NAME pose_tsp_cli_json
         COMMAND pose tsp ${CMAKE_CURRENT_SOURCE_DIR}/planning/data/berlin52.tsp --json --iterations 200)
set_tests_properties(pose_tsp_cli_json PROPERTIES
  PASS_REGULAR_EXPRESSION "^{\"n\": 52, \"length\": 7542, \"ms\": [0-9]+\\.[0-9]+}\n$" TIMEOUT 60)
add_test(NAME pose_tsp_cli_endless_refused
         COMMAND pose tsp ${CMAKE_CURRENT_SOURCE_DIR}/planning/data/berlin52.tsp --time-ms inf)
set_tests_properties(pose_tsp_cli_endless_refused PROPERTIES
  PASS_REGULAR_EXPRESSION "--time-ms inf with --iterations -1 would search without end" TIMEOUT 20)
pose_add_test(pose_sim_test
  SOURCES sim/scene_test.cpp sim/mission_test.cpp sim/ground_truth_test.cpp
          sim/mesh_import_test.cpp
  DEPS pose::sim pose::methods nlohmann_json::nlohmann_json)
pose_add_test(pose_mapping_test
  SOURCES mapping/frame_mapper_test.cpp
  DEPS pose::mapping pose::sim)
pose_add_test(pose_semantic_test
  SOURCES semantic/fusion_test.cpp semantic/object_map_test.cpp
  DEPS pose::semantic opencv_imgproc)
pose_add_test(pose_params_test
  SOURCES params/parameter_set_test.cpp
  DEPS pose::methods)
pose_add_test(pose_methods_test
  SOURCES methods/sedem_mission_test.cpp methods/registry_test.cpp methods/candidate_postures_test.cpp
          methods/mission_ends_test.cpp
  DEPS pose::methods nlohmann_json::nlohmann_json)
pose_add_test(pose_methods_vlm_test
  SOURCES methods/vlm_methods_test.cpp
  DEPS pose::methods nlohmann_json::nlohmann_json opencv_imgcodecs PkgConfig::HTTPLIB)
pose_add_test(pose_vlm_test
  SOURCES vlm/verdict_test.cpp vlm/session_test.cpp vlm/http_provider_test.cpp vlm/inputs_test.cpp
          vlm/geometric_provider_test.cpp
  DEPS pose::vlm nlohmann_json::nlohmann_json opencv_imgcodecs PkgConfig::HTTPLIB)
pose_add_test(pose_eval_test
  SOURCES eval/suite_test.cpp
  DEPS pose::eval nlohmann_json::nlohmann_json)
# The end-to-end suite test drives the `pose` binary.
add_dependencies(pose_eval_test pose)
target_compile_definitions(pose_eval_test PRIVATE POSE_BINARY="$<TARGET_FILE:pose>")

# Recordings: our MCAP writer and reader, the mission recorder, the driven track.
pose_add_test(pose_record_test
  SOURCES record/mcap_test.cpp record/mission_recording_test.cpp
  DEPS pose::record pose::methods nlohmann_json::nlohmann_json)

# Independent readers of a mission's outputs (tests/record/*.cjs, *.py), on one short mission
# (`pose sim --mcap` + run_report.py): the reference MCAP reader (npm @mcap/core, installed once
# into build/npm with Foxglove's schemas) and headless Chromium opening report.html. Node and
# Chromium are Debian packages (scripts/install-deps.sh): the tests never skip.
find_program(POSE_NODE node PATHS /usr/bin NO_DEFAULT_PATH REQUIRED)
find_program(POSE_CHROMIUM chromium PATHS /usr/bin NO_DEFAULT_PATH REQUIRED)
set(POSE_RECORD_RUN ${CMAKE_CURRENT_BINARY_DIR}/record_mission)
add_test(NAME record_npm_install
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/record/npm_install.sh ${PROJECT_BINARY_DIR}/npm)
set_tests_properties(record_npm_install PROPERTIES FIXTURES_SETUP pose_npm TIMEOUT 600)
add_test(NAME record_mission
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/record/make_mission.sh $<TARGET_FILE:pose> ${PROJECT_SOURCE_DIR}
                 ${POSE_RECORD_RUN})
set_tests_properties(record_mission PROPERTIES FIXTURES_SETUP pose_recorded_mission TIMEOUT 600)
add_test(NAME record_mcap_reference_reader
         COMMAND ${POSE_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/record/check_mcap.cjs ${POSE_RECORD_RUN})
set_tests_properties(record_mcap_reference_reader PROPERTIES
  FIXTURES_REQUIRED "pose_npm;pose_recorded_mission" TIMEOUT 300
  ENVIRONMENT "NODE_PATH=${PROJECT_BINARY_DIR}/npm/node_modules")
add_test(NAME record_report_chromium
         COMMAND ${POSE_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/record/check_report.cjs ${POSE_RECORD_RUN}/report.html
                 ${POSE_RECORD_RUN}/report_screenshot.png)
set_tests_properties(record_report_chromium PROPERTIES
  FIXTURES_REQUIRED pose_recorded_mission TIMEOUT 300 ENVIRONMENT "POSE_CHROMIUM=${POSE_CHROMIUM}")
add_test(NAME record_suite_report
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/record/make_suite_report.sh ${PROJECT_SOURCE_DIR} ${POSE_RECORD_RUN}
                 ${CMAKE_CURRENT_BINARY_DIR}/record_suite)
set_tests_properties(record_suite_report PROPERTIES
  FIXTURES_REQUIRED pose_recorded_mission FIXTURES_SETUP pose_suite_report TIMEOUT 120)
add_test(NAME record_suite_report_chromium
         COMMAND ${POSE_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/record/check_report.cjs
                 ${CMAKE_CURRENT_BINARY_DIR}/record_suite/report.html)
set_tests_properties(record_suite_report_chromium PROPERTIES
  FIXTURES_REQUIRED pose_suite_report TIMEOUT 300 ENVIRONMENT "POSE_CHROMIUM=${POSE_CHROMIUM}")
add_test(NAME record_report_data
         COMMAND ${POSE_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/record/check_report_data.py ${POSE_RECORD_RUN})
set_tests_properties(record_report_data PROPERTIES FIXTURES_REQUIRED pose_recorded_mission TIMEOUT 120)

# The planning service: every RPC on loopback, missions through the server, restart.
pose_add_test(pose_service_test
  SOURCES service/service_rpc_test.cpp service/service_mission_test.cpp service/wire_fuzz_test.cpp
          service/arrival_test.cpp service/service_recording_test.cpp service/robustness_test.cpp
          service/crash_safety_test.cpp service/request_properties_test.cpp
  DEPS pose_server pose_sim_client nlohmann_json::nlohmann_json)
add_dependencies(pose_service_test pose)
# The property test drives the rpc_requests harness's dispatch (fuzz/rpc_dispatch.hpp) with
# the harness's seeds as its valid requests.
target_include_directories(pose_service_test PRIVATE ${PROJECT_SOURCE_DIR}/fuzz)
target_compile_definitions(pose_service_test PRIVATE POSE_BINARY="$<TARGET_FILE:pose>"
                           POSE_FUZZ_CORPUS="${PROJECT_SOURCE_DIR}/fuzz/corpus"
                           POSE_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/service/data")

# pose_load's driver (bench/load), briefly: its counts, loss detection and samples.
if(POSE_BUILD_BENCH)
  pose_add_test(pose_load_test SOURCES service/load_test.cpp DEPS pose_load_driver nlohmann_json::nlohmann_json)
  add_dependencies(pose_load_test pose)
  target_compile_definitions(pose_load_test PRIVATE POSE_BINARY="$<TARGET_FILE:pose>")
endif()

# The Python client (Debian's python3-grpcio) against a `pose serve` it starts.
add_test(NAME pose_python_client_test
         COMMAND ${POSE_SYSTEM_PYTHON} ${PROJECT_SOURCE_DIR}/clients/python/tests/test_client.py)
set_tests_properties(pose_python_client_test PROPERTIES
  ENVIRONMENT "POSE_BINARY=$<TARGET_FILE:pose>;PYTHONPATH=${PROJECT_BINARY_DIR}/python"
  TIMEOUT 300)

# Behaviour lock: the missions of tests/behaviour/triples.txt give exactly the metrics.json
# in tests/behaviour/golden/ (compute block aside; scripts/update-golden.sh regenerates).
add_test(NAME pose_behaviour_golden
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/behaviour/check_golden.sh $<TARGET_FILE:pose>
                 ${CMAKE_CURRENT_BINARY_DIR}/tmp/behaviour_golden)
set_tests_properties(pose_behaviour_golden PROPERTIES TIMEOUT 900)
# The same missions forced onto the portable scalar path, as on a CPU without AVX2: every
# SIMD path gives bit-identical maps and query results, so the same locked metrics.
add_test(NAME pose_behaviour_golden_scalar
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/behaviour/check_golden.sh $<TARGET_FILE:pose>
                 ${CMAKE_CURRENT_BINARY_DIR}/tmp/behaviour_golden_scalar)
set_tests_properties(pose_behaviour_golden_scalar PROPERTIES TIMEOUT 900 ENVIRONMENT POSE_SIMD=scalar)

# The installed CMake package, tried as a new user would (engine and robot-client consumers).
add_test(NAME pose_install_test
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install/run_install_test.sh ${PROJECT_BINARY_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/tmp/install_test)
set_tests_properties(pose_install_test PROPERTIES TIMEOUT 900)

# The Slurm backend of `pose bench` against a real Slurm: a private single-node cluster
# (tests/slurm/cluster.sh: munged, slurmctld, slurmd on loopback, Debian's packages from
# scripts/install-deps.sh) started before the tests that need it and stopped after them.
# Its run folder must be short (munge's socket path is limited to 108 bytes), so it lives in
# /tmp under a name fixed by this build folder.
string(MD5 pose_slurm_hash "${PROJECT_BINARY_DIR}")
string(SUBSTRING "${pose_slurm_hash}" 0 8 pose_slurm_hash)
set(POSE_SLURM_RUN_DIR "/tmp/pose-slurm-${pose_slurm_hash}")
add_test(NAME pose_slurm_cluster_start
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/slurm/cluster.sh start ${POSE_SLURM_RUN_DIR})
set_tests_properties(pose_slurm_cluster_start PROPERTIES FIXTURES_SETUP pose_slurm_cluster TIMEOUT 120)
add_test(NAME pose_slurm_cluster_stop
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/slurm/cluster.sh stop ${POSE_SLURM_RUN_DIR})
set_tests_properties(pose_slurm_cluster_stop PROPERTIES FIXTURES_CLEANUP pose_slurm_cluster TIMEOUT 120)
add_executable(pose_slurm_test slurm/slurm_backend_test.cpp)
target_include_directories(pose_slurm_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pose_slurm_test PRIVATE GTest::gtest GTest::gtest_main nlohmann_json::nlohmann_json pose_warnings)
add_dependencies(pose_slurm_test pose)
target_compile_definitions(pose_slurm_test PRIVATE POSE_BINARY="$<TARGET_FILE:pose>"
                           POSE_SLURM_CONF="${POSE_SLURM_RUN_DIR}/slurm.conf"
                           POSE_SLURM_DATA="${CMAKE_CURRENT_SOURCE_DIR}/slurm/data")
gtest_discover_tests(pose_slurm_test DISCOVERY_TIMEOUT 60
                     PROPERTIES ENVIRONMENT "POSE_TEST_TMP=${CMAKE_CURRENT_BINARY_DIR}/tmp"
                                FIXTURES_REQUIRED pose_slurm_cluster TIMEOUT 900)
