cmake_minimum_required(VERSION 3.22)
# C is enabled because PCL's CMake config (later modules) pulls VTK, which needs it.
project(pose VERSION 0.1.0 DESCRIPTION "POSE: pose-aware semantic exploration engine"
        LANGUAGES C CXX)

option(POSE_BUILD_TESTS "Build the GoogleTest suites" ON)
option(POSE_BUILD_BENCH "Build the Google Benchmark microbenchmarks" ON)
option(POSE_WITH_CUDA "Build the CUDA kernels (none yet; reserved)" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)

list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(Ccache)
include(Warnings)
include(Dependencies)
# Before the modules: their INSTALL_INTERFACE include paths read CMAKE_INSTALL_INCLUDEDIR.
include(GNUInstallDirs)

add_subdirectory(engine)
add_subdirectory(proto)
add_subdirectory(service)
add_subdirectory(clients)

if(POSE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(POSE_BUILD_BENCH)
  add_subdirectory(bench)
endif()

include(Install)
