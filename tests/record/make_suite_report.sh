#!/usr/bin/env bash
# A suite folder around the recorded mission (two "methods" whose median run is that mission,
# suite.json as `pose bench` writes it) and its report (suite_report.py): the suite report's
# 3D view with its run picker, for record_suite_report_chromium.
#   make_suite_report.sh SOURCE_DIR RUN_DIR OUT_DIR
set -euo pipefail
src="$1" run="$2" out="$3"
rm -rf "$out"
mkdir -p "$out"
/usr/bin/python3 - "$run" "$out" <<'PY'
import json, os, sys
run, out = sys.argv[1], sys.argv[2]
m = json.load(open(os.path.join(run, "metrics.json")))
grid = [s["t"] for s in m["timeseries"]]
methods = [{"method": name, "runs": 1, "median_run_dir": run,
            "mean_c_o": [s["c_o"] for s in m["timeseries"]], "std_c_o": [0.0] * len(grid),
            "mean_c_s": [s["c_s"] for s in m["timeseries"]], "std_c_s": [0.0] * len(grid)}
           for name in ("pose", "sedem")]
suite = {"scenes": [{"scene": m["scene"], "grid_s": grid, "horizon_s": grid[-1], "methods": methods}],
         "runs": [{"dir": run, "scene": m["scene"], "method": name, "seed": m["seed"], "end_reason": m["end_reason"],
                   "t_eff_s": m["t_eff_s"], "c_o": m["c_o"], "n_post": m["n_post"]} for name in ("pose", "sedem")]}
json.dump(suite, open(os.path.join(out, "suite.json"), "w"))
PY
/usr/bin/python3 "$src/bench/scripts/suite_report.py" "$out" >"$out.log"
grep -q "view3d-run" "$out/report.html"
echo "suite report in $out"
