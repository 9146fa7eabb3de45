# Clients of the planning service: the robot-side C++ library and the Python client.
add_subdirectory(cpp)
