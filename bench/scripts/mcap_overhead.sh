#!/usr/bin/env bash
# What recording a mission costs: `pose sim` without and with --mcap, same scene, method and
# seed, alternating (A B A B ...) so that the machine's load drifts over both; one run at a
# time. Prints per run the process's wall and CPU (user + sys) time, the mission loop's wall
# time (metrics.json compute.wall_s), the recorder's own time and the file sizes
# (mission.mcap, view3d_data.js). On a shared machine the CPU time is the steadier figure.
#   bench/scripts/mcap_overhead.sh POSE OUT [REPEATS] [SCENES...]
set -euo pipefail
pose="$1" out="$2" repeats="${3:-2}"
shift $(($# < 3 ? $# : 3))
scenes=("$@")
((${#scenes[@]})) || scenes=(factory_a factory_b warehouse machine_shop)
mkdir -p "$out"
printf '%-13s %-5s %3s %10s %8s %10s %11s %9s %10s\n' scene mcap rep process_s cpu_s mission_s recorder_s mcap_MB view3d_MB
for scene in "${scenes[@]}"; do
  for ((rep = 1; rep <= repeats; rep++)); do
    for with in no yes; do
      dir="$out/$scene/${with}_$rep"
      rm -rf "$dir"
      mkdir -p "$dir"
      args=(sim --scene "$scene" --method pose --seed 1 --no-clouds --out "$dir")
      [[ $with == yes ]] && args+=(--mcap "$dir/mission.mcap")
      /usr/bin/time -f '%e %U %S' -o "$dir/time.txt" "$pose" "${args[@]}" >"$dir/stdout.log" 2>&1
      read -r wall user sys <"$dir/time.txt"
      mission=$(/usr/bin/python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['compute']['wall_s'])" "$dir/metrics.json")
      recorder=$(sed -n 's/.* \([0-9.]*\) s to encode and write$/\1/p' "$dir/stdout.log")
      mcap_mb=$([[ -f $dir/mission.mcap ]] && echo "scale=1; $(stat -c %s "$dir/mission.mcap") / 1000000" | bc || echo -)
      view_mb=$(echo "scale=2; $(stat -c %s "$dir/view3d_data.js") / 1000000" | bc)
      printf '%-13s %-5s %3d %10.1f %8.1f %10.1f %11s %9s %10s\n' "$scene" "$with" "$rep" "$wall" \
        "$(echo "$user + $sys" | bc)" "$mission" "${recorder:--}" "$mcap_mb" "$view_mb"
    done
  done
done
