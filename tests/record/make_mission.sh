#!/usr/bin/env bash
# The short mission the recording tests read: `pose sim` (method pose, factory_a, 60 s)
# with --mcap, then its report (run_report.py, with the 3D view).
#   make_mission.sh POSE_BINARY SOURCE_DIR OUT_DIR
set -euo pipefail
pose="$1" src="$2" out="$3"
rm -rf "$out"
"$pose" sim --scene factory_a --method pose --seed 2 --time-limit 60 --no-clouds --out "$out" \
  --mcap "$out/mission.mcap" >"$out.log" 2>&1 || { cat "$out.log"; exit 1; }
/usr/bin/python3 "$src/bench/scripts/run_report.py" "$out" "$src/bench/paper/paper_results.json" >>"$out.log"
test -f "$out/report.html" -a -f "$out/js/three.min.js" -a -f "$out/view3d_data.js"
echo "mission and report in $out"
