# Install the libraries, headers and the `pose` binary with an exported CMake package, so
# that other projects can `find_package(pose)` and link `pose::engine`, or
# `find_package(pose COMPONENTS robot_client)` and link only `pose::robot_client`.
# Three export sets, so that a robot program needs none of the engine's heavy dependencies:
#   poseCoreTargets   core, robot (Eigen only)
#   poseTargets       the rest of the engine (component `engine`, the default)
#   poseClientTargets proto, wire, robot_client (component `robot_client`)
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/engine/include/pose
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/clients/cpp/include/pose
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES ${PROJECT_BINARY_DIR}/proto_gen/pose/v1/pose.pb.h ${PROJECT_BINARY_DIR}/proto_gen/pose/v1/pose.grpc.pb.h
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/pose/v1)
install(FILES ${PROJECT_SOURCE_DIR}/engine/profiles/sim.yaml ${PROJECT_SOURCE_DIR}/engine/profiles/real.yaml
        DESTINATION ${CMAKE_INSTALL_DATADIR}/pose/profiles)

set(POSE_CORE_MODULES pose_core pose_robot)
set(POSE_REST_MODULES ${POSE_ENGINE_MODULES})
list(REMOVE_ITEM POSE_REST_MODULES ${POSE_CORE_MODULES})
install(TARGETS ${POSE_CORE_MODULES} EXPORT poseCoreTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS ${POSE_REST_MODULES} pose_engine EXPORT poseTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS pose_proto pose_wire pose_robot_client EXPORT poseClientTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
foreach(set poseCoreTargets poseTargets poseClientTargets)
  install(EXPORT ${set} NAMESPACE pose:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/pose)
endforeach()
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/poseConfig.cmake.in
  ${PROJECT_BINARY_DIR}/poseConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/pose)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/poseConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/poseConfig.cmake ${PROJECT_BINARY_DIR}/poseConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/pose)
