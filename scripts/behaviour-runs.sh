#!/usr/bin/env bash
# Runs a fixed slice of (scene, method, seed) missions with a given pose binary into OUT, so
# that two builds can be compared with scripts/compare-metrics.py (behaviour equality).
#   scripts/behaviour-runs.sh POSE_BINARY OUT [TIME_LIMIT_S]
# The slice covers every method and the three paper scenes; runs are short (default 240 s
# simulated) so the whole slice takes a few minutes on one core each, two at a time.
set -euo pipefail
pose="$1"; out="$2"; limit="${3:-240}"
triples=(
  "factory_a pose 1" "factory_a sedem 2" "factory_a vlm-at-arrival 3" "factory_a pose-wo-aa 4"
  "factory_b pose-wo-vp 1" "factory_b sedem-5dof 2" "factory_b pose-wo-ps 3"
  "warehouse pose 2" "warehouse sedem 1" "machine_shop pose 1"
)
run() {
  local scene=$1 method=$2 seed=$3
  local dir="$out/$scene/$method/seed_$seed"
  mkdir -p "$dir"
  "$pose" sim --scene "$scene" --method "$method" --seed "$seed" --out "$dir" --time-limit "$limit" \
    --start-jitter 2 --no-clouds >"$dir/stdout.log" 2>&1 || echo "FAILED: $scene $method $seed (see $dir/stdout.log)"
}
i=0
for t in "${triples[@]}"; do
  run $t &
  i=$((i + 1))
  if ((i % 2 == 0)); then wait; fi
done
wait
echo "runs in $out"
