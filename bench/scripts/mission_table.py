#!/usr/bin/env python3
"""Summarises mission runs (DIR/<scene>/seed_<n>/metrics.json) as a markdown table:
mean ± std of t_eff, L_eff, C_o, C_s over the seeds of each scene, the runs that finished by
the termination rule, and the planner cycle times (mean of means, worst p95, worst max)."""
import json, pathlib, statistics, sys

def ms(values):
    return (statistics.mean(values), statistics.pstdev(values) if len(values) > 1 else 0.0)

root = pathlib.Path(sys.argv[1])
print("| scene | runs | finished | t_eff [s] | L_eff [m] | C_o | C_s | planner mean / p95 / max [ms] |")
print("|---|---|---|---|---|---|---|---|")
for scene_dir in sorted(p for p in root.iterdir() if p.is_dir()):
    runs = [json.loads(m.read_text()) for m in sorted(scene_dir.glob("seed_*/metrics.json"))]
    if not runs:
        continue
    fin = sum(1 for r in runs if r["finished"])
    cols = []
    for key, fmt in (("t_eff_s", "{:.0f} ± {:.0f}"), ("l_eff_m", "{:.0f} ± {:.0f}"),
                     ("c_o", "{:.2f} ± {:.2f}"), ("c_s", "{:.2f} ± {:.2f}")):
        cols.append(fmt.format(*ms([r[key] for r in runs])))
    planner = [r["compute"]["planner"] for r in runs if "planner" in r["compute"]]
    pl = "{:.0f} / {:.0f} / {:.0f}".format(statistics.mean(p["mean_ms"] for p in planner),
                                           max(p["p95_ms"] for p in planner),
                                           max(p["max_ms"] for p in planner)) if planner else "-"
    reasons = sorted({r["end_reason"] for r in runs})
    print(f"| {scene_dir.name} | {len(runs)} | {fin} ({', '.join(reasons)}) | " + " | ".join(cols) + f" | {pl} |")
