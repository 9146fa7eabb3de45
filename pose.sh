#!/usr/bin/env bash
# POSE launcher: install missing packages -> configure -> build -> run a verb.
#   ./pose.sh demo    the main job: pose serve on loopback + the simulated robot through it (out/demo/)
#   ./pose.sh test    build and run every test with ctest
#   ./pose.sh bench   the paper's benchmark suite (pose bench --suite paper; writes out/bench/)
#   ./pose.sh microbench  build and run the microbenchmarks
#   ./pose.sh build   only set up and build
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
cd "$root"
build_dir="${POSE_BUILD_DIR:-$root/build}"
jobs="${POSE_JOBS:-$(nproc)}"

setup_and_build() {
  "$root/scripts/install-deps.sh"
  if [[ ! -f "$build_dir/CMakeCache.txt" ]]; then
    cmake -S "$root" -B "$build_dir" -DCMAKE_BUILD_TYPE=Release >/dev/null
  fi
  # Hide make's progress lines, keep warnings and errors; the build's own status decides.
  local rc_file="$build_dir/.build_rc"
  { cmake --build "$build_dir" -j "$jobs" 2>&1; echo $? >"$rc_file"; } \
    | grep --line-buffered -vE '^\[ *[0-9]+%\] (Building|Linking|Built target)|^g?make\[[0-9]+\]: (Entering|Leaving)' \
    || true
  local rc
  rc=$(cat "$rc_file")
  if ((rc != 0)); then echo "pose: build failed (exit $rc)" >&2; exit "$rc"; fi
}

verb="${1:-demo}"
shift || true
case "$verb" in
  build) setup_and_build ;;
  demo)
    setup_and_build
    "$build_dir/bin/pose" demo --out "$root/out/demo" "$@" ;;
  test)
    setup_and_build
    ctest --test-dir "$build_dir" --output-on-failure -j "$jobs" "$@" ;;
  bench)
    setup_and_build
    "$build_dir/bin/pose" bench --suite paper --runs 6 --jobs 2 --out "$root/out/bench" "$@" ;;
  microbench)
    setup_and_build
    "$build_dir/bin/pose_microbench" "$@" ;;
  *)
    echo "usage: ./pose.sh {demo|test|bench|microbench|build} [args...]" >&2; exit 2 ;;
esac
