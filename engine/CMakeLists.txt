# libpose_engine: all computation, no gRPC inside. One static library per module,
# each with a pose:: alias and its dependencies stated PUBLIC/PRIVATE.
set(POSE_ENGINE_MODULES "" CACHE INTERNAL "")

function(pose_add_module name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  set(target pose_${name})
  add_library(${target} STATIC ${ARG_SOURCES})
  add_library(pose::${name} ALIAS ${target})
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(${target} PUBLIC ${ARG_PUBLIC_DEPS}
                                  PRIVATE ${ARG_PRIVATE_DEPS} $<BUILD_INTERFACE:pose_warnings>)
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${name})
  set(POSE_ENGINE_MODULES ${POSE_ENGINE_MODULES} ${target} CACHE INTERNAL "")
endfunction()

pose_add_module(core
  SOURCES src/core/error.cpp src/core/file_io.cpp
  PUBLIC_DEPS Eigen3::Eigen)

# The robot's vocabulary: body state, commands, detector masks, the command-source seam.
# Below the planner, the simulator and the service, so that each of them speaks it.
pose_add_module(robot
  SOURCES src/robot/command.cpp
  PUBLIC_DEPS pose::core)

# Parameter profiles (engine/profiles/*.yaml), embedded in the library at build time.
set(POSE_PROFILE_NAMES sim real)
set(POSE_PROFILE_ENTRIES "")
foreach(profile ${POSE_PROFILE_NAMES})
  set(profile_file ${CMAKE_CURRENT_SOURCE_DIR}/profiles/${profile}.yaml)
  file(READ ${profile_file} profile_text)
  string(APPEND POSE_PROFILE_ENTRIES "      {\"${profile}\", R\"POSEYAML(${profile_text})POSEYAML\"},\n")
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${profile_file})
endforeach()
configure_file(src/params/builtin_profiles.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/builtin_profiles.cpp @ONLY)
pose_add_module(params
  SOURCES src/params/parameter_set.cpp ${CMAKE_CURRENT_BINARY_DIR}/generated/builtin_profiles.cpp
  PUBLIC_DEPS pose::core
  PRIVATE_DEPS yaml-cpp)

pose_add_module(map
  SOURCES src/map/occupancy_map.cpp src/map/map_snapshot.cpp src/map/map_export.cpp
  PUBLIC_DEPS pose::core tsl::robin_map
  PRIVATE_DEPS ZLIB::ZLIB)

pose_add_module(raycast
  SOURCES src/raycast/scan_inserter.cpp src/raycast/ray_queries.cpp src/raycast/reference_queries.cpp
          src/raycast/simd.cpp src/raycast/reach_cache.cpp src/raycast/internal/free_space_scalar.cpp
          src/raycast/internal/free_space_avx2.cpp src/raycast/internal/free_space_avx512.cpp
          src/raycast/bundle_walk.cpp src/raycast/internal/map_walk_avx512.cpp
          src/raycast/mesh_scene.cpp src/raycast/triangle_mesh.cpp
  PUBLIC_DEPS pose::map
  PRIVATE_DEPS TBB::tbb embree)
# The SIMD walkers use function target attributes (the build stays portable x86-64); no
# floating-point contraction, so that every lane does RayWalker's exact arithmetic.
set_source_files_properties(src/raycast/internal/free_space_avx2.cpp src/raycast/internal/free_space_avx512.cpp
  src/raycast/internal/map_walk_avx512.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
target_include_directories(pose_raycast PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)

pose_add_module(sensors
  SOURCES src/sensors/lidar_model.cpp src/sensors/omni_camera.cpp src/sensors/fusion.cpp
  PUBLIC_DEPS pose::raycast pose::robot opencv_core
  PRIVATE_DEPS TBB::tbb)

pose_add_module(semantic
  SOURCES src/semantic/object_model.cpp src/semantic/object_map.cpp src/semantic/voxel_grid_filter.cpp
          src/semantic/oriented_box.cpp src/semantic/object_export.cpp src/semantic/object_snapshot.cpp
  PUBLIC_DEPS pose::sensors pose::map
  PRIVATE_DEPS ${PCL_LIBRARIES} CGAL::CGAL nlohmann_json::nlohmann_json ZLIB::ZLIB opencv_imgcodecs)
target_include_directories(pose_semantic PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src/semantic)
target_include_directories(pose_semantic SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})

pose_add_module(mapping
  SOURCES src/mapping/frame_mapper.cpp
  PUBLIC_DEPS pose::raycast pose::sensors pose::semantic)

pose_add_module(sim
  SOURCES src/sim/demo_world.cpp src/sim/scene_loader.cpp src/sim/mesh_import.cpp
          src/sim/sim_world.cpp src/sim/spot.cpp src/sim/ground_truth.cpp src/sim/tour.cpp
          src/sim/mission.cpp src/sim/mission_output.cpp src/sim/closed_surface.cpp
          src/sim/scene_solids.cpp src/sim/observability.cpp src/sim/viewpoint_marks.cpp
          src/sim/view3d_data.cpp
  PUBLIC_DEPS pose::robot pose::sensors pose::semantic pose::mapping
  PRIVATE_DEPS yaml-cpp assimp::assimp TBB::tbb nlohmann_json::nlohmann_json
               opencv_core opencv_imgproc opencv_imgcodecs ZLIB::ZLIB)
# Built-in scenes are read from the source tree unless POSE_SCENES_DIR says otherwise.
set_source_files_properties(src/sim/scene_loader.cpp PROPERTIES
  COMPILE_DEFINITIONS POSE_SOURCE_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")

pose_add_module(planning
  SOURCES src/planning/tsp/cost_matrix.cpp src/planning/tsp/held_karp.cpp
          src/planning/tsp/symmetric_reduction.cpp src/planning/tsp/candidates.cpp
          src/planning/tsp/one_tree.cpp src/planning/tsp/lin_kernighan.cpp src/planning/tsp/tsp_solver.cpp
          src/planning/tsp/tsplib.cpp src/planning/tsp/tsp_corpus.cpp
          src/planning/traversability.cpp src/planning/path_search.cpp src/planning/exploration.cpp
          src/planning/semantic_viewpoints.cpp src/planning/exploration_planner.cpp
          src/planning/tour_costs.cpp src/planning/executor.cpp src/planning/arrival_posture.cpp
          src/planning/posture.cpp src/planning/candidate_table.cpp
          src/planning/posture_rays.cpp src/planning/posture_cache.cpp src/planning/internal/posture_walk_avx2.cpp
          src/planning/internal/posture_walk_avx512.cpp
  PUBLIC_DEPS pose::core pose::robot pose::map pose::raycast pose::semantic opencv_core
  PRIVATE_DEPS opencv_imgproc TBB::tbb)
target_include_directories(pose_planning PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src/planning
                                                 ${CMAKE_CURRENT_SOURCE_DIR}/src)
set_source_files_properties(src/planning/internal/posture_walk_avx2.cpp src/planning/internal/posture_walk_avx512.cpp
  PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")

pose_add_module(vlm
  SOURCES src/vlm/verdict.cpp src/vlm/providers.cpp src/vlm/offline_provider.cpp src/vlm/geometric_provider.cpp
          src/vlm/openai_provider.cpp src/vlm/inputs.cpp src/vlm/session.cpp
          src/vlm/session_manager.cpp
  PUBLIC_DEPS pose::planning pose::sensors
  PRIVATE_DEPS CURL::libcurl nlohmann_json::nlohmann_json opencv_core opencv_imgproc opencv_imgcodecs)

pose_add_module(methods
  SOURCES src/methods/registry.cpp src/methods/profile.cpp src/methods/planner_tour.cpp
  PUBLIC_DEPS pose::planning pose::sim pose::vlm pose::params)

# Recordings of missions: MCAP files (our writer and reader of the published format) with
# Foxglove's JSON schemas; no gRPC, nothing of the service.
pose_add_module(record
  SOURCES src/record/mcap_writer.cpp src/record/mcap_reader.cpp src/record/foxglove.cpp
          src/record/mission_recorder.cpp
  PUBLIC_DEPS pose::sim opencv_core
  PRIVATE_DEPS nlohmann_json::nlohmann_json ZLIB::ZLIB opencv_imgcodecs)

pose_add_module(eval
  SOURCES src/eval/suite.cpp
  PUBLIC_DEPS pose::core
  PRIVATE_DEPS nlohmann_json::nlohmann_json)

# Umbrella target: link this to get the whole engine.
add_library(pose_engine INTERFACE)
add_library(pose::engine ALIAS pose_engine)
target_link_libraries(pose_engine INTERFACE ${POSE_ENGINE_MODULES})
set_target_properties(pose_engine PROPERTIES EXPORT_NAME engine)
