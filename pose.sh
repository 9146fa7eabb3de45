#!/usr/bin/env bash
# POSE launcher: install missing packages -> configure -> build -> run a verb.
#   ./pose.sh demo    the main job: pose serve on loopback + the simulated robot through it (out/demo/)
#   ./pose.sh test    build and run every test with ctest
#   ./pose.sh bench   the paper's benchmark suite (pose bench --suite paper; writes out/bench/)
#   ./pose.sh microbench  build and run the microbenchmarks
#   ./pose.sh fuzz [SECONDS] [HARNESS...]  the libFuzzer build (clang, ASan + UBSan, in build-fuzz/),
#                     then each harness (default: all) SECONDS (default 60) on its seeds (fuzz/README.md)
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
  fuzz)
    "$root/scripts/install-deps.sh"
    seconds="${1:-60}"
    shift || true
    fuzz_dir="${POSE_FUZZ_BUILD_DIR:-$root/build-fuzz}"
    if [[ ! -f "$fuzz_dir/CMakeCache.txt" ]]; then
      cmake -S "$root" -B "$fuzz_dir" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_COMPILER=clang \
        -DCMAKE_CXX_COMPILER=clang++ -DPOSE_FUZZ=ON -DPOSE_BUILD_TESTS=OFF -DPOSE_BUILD_BENCH=OFF >/dev/null
    fi
    harnesses=("$@")
    if ((${#harnesses[@]} == 0)); then
      read -r -a harnesses < <(sed -n '/^set(POSE_FUZZ_HARNESSES/,/)/p' "$root/fuzz/CMakeLists.txt" |
                               tr -d '()' | sed 's/set//; s/POSE_FUZZ_HARNESSES//' | tr '\n' ' ')
    fi
    cmake --build "$fuzz_dir" -j "$jobs" --target "${harnesses[@]/#/pose_fuzz_}"
    failed=0
    for h in "${harnesses[@]}"; do
      echo "== $h (${seconds} s)"
      "$root/fuzz/run_harness.sh" "$fuzz_dir/bin/pose_fuzz_$h" "$seconds" "$root/fuzz/corpus/$h" \
        "$fuzz_dir/fuzz/work/$h" || failed=1
    done
    exit "$failed" ;;
  *)
    echo "usage: ./pose.sh {demo|test|bench|microbench|build|fuzz} [args...]" >&2; exit 2 ;;
esac
