#!/usr/bin/env bash
# Runs the missions of tests/behaviour/triples.txt with POSE into OUT (two at a time), in the
# layout scripts/compare-metrics.py compares: OUT/<scene>/<method>/seed_<k>/metrics.json.
#   tests/behaviour/run_triples.sh POSE OUT
set -euo pipefail
pose="$1"; out="$2"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
pids=()
while read -r scene method seed limit; do
  [[ -z "$scene" || "$scene" == \#* ]] && continue
  dir="$out/$scene/$method/seed_$seed"
  mkdir -p "$dir"
  "$pose" sim --scene "$scene" --method "$method" --seed "$seed" --time-limit "$limit" --start-jitter 2 \
    --no-clouds --out "$dir" >"$dir/stdout.log" 2>&1 &
  pids+=($!)
  if (( ${#pids[@]} == 2 )); then wait "${pids[0]}" || { echo "failed: see $out"; exit 1; }; pids=("${pids[1]}"); fi
done <"$here/triples.txt"
for p in "${pids[@]}"; do wait "$p" || { echo "failed: see $out"; exit 1; }; done
