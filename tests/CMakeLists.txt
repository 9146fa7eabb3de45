# One test executable per module (tests/<module>/*_test.cpp), registered with ctest.
function(pose_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main pose_warnings)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
                       PROPERTIES ENVIRONMENT "POSE_TEST_TMP=${CMAKE_CURRENT_BINARY_DIR}/tmp")
endfunction()

pose_add_test(pose_map_test
  SOURCES map/occupancy_map_test.cpp map/map_snapshot_test.cpp
  DEPS pose::map)
pose_add_test(pose_raycast_test
  SOURCES raycast/ray_walker_test.cpp raycast/scan_inserter_test.cpp
          raycast/ray_queries_test.cpp raycast/mesh_scene_test.cpp
  DEPS pose::raycast pose::sim)
pose_add_test(pose_octomap_peer_test
  SOURCES raycast/octomap_peer_test.cpp
  DEPS pose::sim pose_octomap_peer)
pose_add_test(pose_sensors_test
  SOURCES sensors/lidar_model_test.cpp sensors/omni_camera_test.cpp
  DEPS pose::sensors pose::sim opencv_ccalib)
pose_add_test(pose_planning_test
  SOURCES planning/tsp_solver_test.cpp planning/tsplib_test.cpp planning/explore_test.cpp
          planning/posture_test.cpp planning/arrival_posture_test.cpp planning/tour_costs_test.cpp
  DEPS pose::planning)
pose_add_test(pose_sim_test
  SOURCES sim/scene_test.cpp sim/mission_test.cpp sim/ground_truth_test.cpp
          sim/mesh_import_test.cpp
  DEPS pose::sim pose::methods nlohmann_json::nlohmann_json)
pose_add_test(pose_semantic_test
  SOURCES semantic/fusion_test.cpp semantic/object_map_test.cpp
  DEPS pose::semantic opencv_imgproc)
pose_add_test(pose_params_test
  SOURCES params/parameter_set_test.cpp
  DEPS pose::methods)
pose_add_test(pose_methods_test
  SOURCES methods/sedem_mission_test.cpp methods/registry_test.cpp methods/mission_ends_test.cpp
  DEPS pose::methods nlohmann_json::nlohmann_json)
pose_add_test(pose_methods_vlm_test
  SOURCES methods/vlm_methods_test.cpp
  DEPS pose::methods nlohmann_json::nlohmann_json opencv_imgcodecs PkgConfig::HTTPLIB)
pose_add_test(pose_vlm_test
  SOURCES vlm/verdict_test.cpp vlm/session_test.cpp vlm/http_provider_test.cpp vlm/inputs_test.cpp
  DEPS pose::vlm nlohmann_json::nlohmann_json opencv_imgcodecs PkgConfig::HTTPLIB)
pose_add_test(pose_eval_test
  SOURCES eval/suite_test.cpp
  DEPS pose::eval nlohmann_json::nlohmann_json)
# The end-to-end suite test drives the `pose` binary.
add_dependencies(pose_eval_test pose)
target_compile_definitions(pose_eval_test PRIVATE POSE_BINARY="$<TARGET_FILE:pose>")

# The planning service: every RPC on loopback, missions through the server, restart.
pose_add_test(pose_service_test
  SOURCES service/service_rpc_test.cpp service/service_mission_test.cpp service/wire_fuzz_test.cpp
          service/arrival_test.cpp
  DEPS pose_server pose_sim_client nlohmann_json::nlohmann_json)
add_dependencies(pose_service_test pose)
target_compile_definitions(pose_service_test PRIVATE POSE_BINARY="$<TARGET_FILE:pose>"
                           POSE_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/service/data")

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

# The installed CMake package, tried as a new user would (engine and robot-client consumers).
add_test(NAME pose_install_test
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install/run_install_test.sh ${PROJECT_BINARY_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/tmp/install_test)
set_tests_properties(pose_install_test PROPERTIES TIMEOUT 900)
