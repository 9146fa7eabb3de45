# Use ccache when present: rebuilds on CI's 2 cores are mostly cache hits.
find_program(POSE_CCACHE ccache)
if(POSE_CCACHE)
  set(CMAKE_C_COMPILER_LAUNCHER ${POSE_CCACHE})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${POSE_CCACHE})
endif()
