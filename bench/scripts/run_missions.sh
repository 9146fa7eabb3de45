#!/usr/bin/env bash
# Runs `pose sim --method METHOD` for every scene × seed, two at a time, into
# OUT/<scene>/seed_<n>/, then prints the summary table (bench/scripts/mission_table.py).
#   bench/scripts/run_missions.sh sedem "warehouse factory_a factory_b" "1 2 3 4 5 6" out/bench_sedem
set -euo pipefail
method="$1"; scenes="$2"; seeds="$3"; out="$4"
root="$(cd "$(dirname "$0")/../.." && pwd)"
pose="${POSE:-$root/build/bin/pose}"   # POSE=path runs another binary
mkdir -p "$out"
jobs=()
for scene in $scenes; do
  for seed in $seeds; do jobs+=("$scene $seed"); done
done
export POSE_OUT="$out" POSE_BIN="$pose" POSE_METHOD="$method"
printf '%s\n' "${jobs[@]}" | xargs -P "${POSE_JOBS:-2}" -L 1 bash -c '
  dir="$POSE_OUT/$0/seed_$1"
  if [[ -f "$dir/metrics.json" ]]; then exit 0; fi   # resumable: finished runs are kept
  mkdir -p "$dir"
  if "$POSE_BIN" sim --scene "$0" --method "$POSE_METHOD" --seed "$1" --out "$dir" > "$dir/stdout.log" 2>&1; then
    echo "done: $0 seed $1: $(grep "^end:" "$dir/stdout.log")"
  else
    echo "FAILED: $0 seed $1 (see $dir/stdout.log)"
  fi' || true
/usr/bin/python3 "$root/bench/scripts/mission_table.py" "$out"
