# A new user's project: find the installed engine and link pose::engine (tests/install).
cmake_minimum_required(VERSION 3.22)
project(pose_engine_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(pose REQUIRED)
add_executable(engine_consumer main.cpp)
target_link_libraries(engine_consumer PRIVATE pose::engine)
