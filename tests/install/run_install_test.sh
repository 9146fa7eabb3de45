#!/usr/bin/env bash
# ctest pose_install_test: installs the build into a temporary prefix, then configures,
# builds and runs two consumers as a new user would — one of pose::engine, one of
# pose::robot_client — and checks that the robot program links no PCL, CGAL, Assimp, Embree
# or VTK.
#   tests/install/run_install_test.sh BUILD_DIR WORK_DIR
set -euo pipefail
build="$1"; work="$2"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
rm -rf "$work"
mkdir -p "$work"
cmake --install "$build" --prefix "$work/prefix" >"$work/install.log"
for c in engine_consumer client_consumer; do
  echo "== $c"
  cmake -S "$here/$c" -B "$work/$c" -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH="$work/prefix" >"$work/$c.configure.log" 2>&1 \
    || { cat "$work/$c.configure.log"; exit 1; }
  cmake --build "$work/$c" -j 2 >"$work/$c.build.log" 2>&1 || { tail -40 "$work/$c.build.log"; exit 1; }
  "$work/$c/$c"
done
if ldd "$work/client_consumer/client_consumer" | grep -Ei 'libpcl|libcgal|libassimp|libembree|libvtk|libtbb'; then
  echo "the robot client program links engine-only libraries (above)"
  exit 1
fi
echo "install test passed"
