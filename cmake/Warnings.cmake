# Warning flags for our own targets only (never for third-party headers).
add_library(pose_warnings INTERFACE)
target_compile_options(pose_warnings INTERFACE
  $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
    -Wold-style-cast -Wcast-align -Wunused -Woverloaded-virtual -Wconversion
    -Wno-sign-conversion -Wformat=2>)
