# Every third-party dependency is found here, once. All are Debian 12 packages;
# scripts/install-deps.sh installs them. Nothing is downloaded at configure time.
find_package(Threads REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(TBB REQUIRED)
find_package(embree 3 REQUIRED)
find_package(tsl-robin-map REQUIRED)
find_package(ZLIB REQUIRED)
find_package(CLI11 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(assimp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CURL REQUIRED)  # the OpenAI-compatible VLM client
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs ccalib)
find_package(CGAL 5 REQUIRED)
# PCL's config pulls VTK, which needs the C language (enabled in project()) and MPI found.
find_package(MPI COMPONENTS C QUIET)
find_package(PCL 1.13 REQUIRED COMPONENTS common filters io)

if(POSE_BUILD_TESTS)
  find_package(GTest REQUIRED)
  include(GoogleTest)
  # cpp-httplib: loopback Chat Completions servers in the VLM client tests only.
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
endif()
if(POSE_BUILD_BENCH)
  find_package(benchmark REQUIRED)
endif()
if(POSE_BUILD_TESTS OR POSE_BUILD_BENCH)
  # OctoMap is a peer for agreement tests and benchmarks only; the engine never links it.
  find_package(octomap REQUIRED)
  add_library(pose_octomap_peer INTERFACE)
  target_include_directories(pose_octomap_peer SYSTEM INTERFACE ${OCTOMAP_INCLUDE_DIRS})
  target_link_libraries(pose_octomap_peer INTERFACE ${OCTOMAP_LIBRARIES})
endif()

# embree's config exports the target `embree`.
if(NOT TARGET embree)
  message(FATAL_ERROR "embree 3 found but it did not define the `embree` target")
endif()

# The planning service: Protobuf and gRPC (C++ and the Python plugin for clients/python).
find_package(Protobuf 3.21 REQUIRED)
find_package(gRPC CONFIG REQUIRED)
find_program(POSE_GRPC_CPP_PLUGIN grpc_cpp_plugin REQUIRED)
find_program(POSE_GRPC_PYTHON_PLUGIN grpc_python_plugin REQUIRED)
# The Python client and its test use Debian's interpreter (python3-grpcio, python3-protobuf).
find_program(POSE_SYSTEM_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH REQUIRED)
