#!/usr/bin/env python3
"""Summarises mission runs as a markdown table: for every DIR given (DIR/<scene>/seed_<n>/
metrics.json, as bench/scripts/run_missions.sh writes them) and scene, mean ± std over the
seeds of t_eff, L_eff, N_post, C_o, C_s, the runs that finished by the termination rule,
and the planner cycle times (mean of the runs' means, worst p95, worst max)."""
import json, pathlib, statistics, sys


def ms(values):
    return (statistics.mean(values), statistics.pstdev(values) if len(values) > 1 else 0.0)


rows = []
for root in map(pathlib.Path, sys.argv[1:]):
    for scene_dir in sorted(p for p in root.iterdir() if p.is_dir()):
        runs = [json.loads(m.read_text()) for m in sorted(scene_dir.glob("seed_*/metrics.json"))]
        if runs:
            rows.append((scene_dir.name, runs[0]["method"], runs))

print("| scene | method | runs | finished | t_eff [s] | L_eff [m] | N_post | C_o | C_s | planner mean / p95 / max [ms] |")
print("|---|---|---|---|---|---|---|---|---|---|")
for scene, method, runs in sorted(rows, key=lambda r: r[0]):
    fin = sum(1 for r in runs if r["finished"])
    cols = []
    for key, fmt in (("t_eff_s", "{:.0f} ± {:.0f}"), ("l_eff_m", "{:.0f} ± {:.0f}"), ("n_post", "{:.1f} ± {:.1f}"),
                     ("c_o", "{:.2f} ± {:.2f}"), ("c_s", "{:.2f} ± {:.2f}")):
        cols.append(fmt.format(*ms([r[key] for r in runs])))
    planner = [r["compute"]["planner"] for r in runs if "planner" in r["compute"]]
    pl = "{:.0f} / {:.0f} / {:.0f}".format(statistics.mean(p["mean_ms"] for p in planner),
                                           max(p["p95_ms"] for p in planner),
                                           max(p["max_ms"] for p in planner)) if planner else "-"
    reasons = sorted({r["end_reason"] for r in runs})
    print(f"| {scene} | {method} | {len(runs)} | {fin} ({', '.join(reasons)}) | " + " | ".join(cols) + f" | {pl} |")
