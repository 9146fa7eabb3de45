# Install the engine libraries and headers with an exported package so that
# other projects can `find_package(pose)` and link `pose::engine`.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/engine/include/pose
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS ${POSE_ENGINE_MODULES} pose_engine pose_warnings EXPORT poseTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(EXPORT poseTargets NAMESPACE pose:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/pose)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/poseConfig.cmake.in
  ${PROJECT_BINARY_DIR}/poseConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/pose)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/poseConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/poseConfig.cmake ${PROJECT_BINARY_DIR}/poseConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/pose)
