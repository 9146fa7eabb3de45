#!/usr/bin/python3
"""Figures and report of a `pose bench --suite paper` folder, drawn from its JSON.

usage: suite_report.py DIR [PAPER_JSON]
writes DIR/fig_coverage.png, DIR/fig_trajectories.png, DIR/report.html (with a 3D view of each
method's median-C_o run per scene; three.js and the viewer are copied into DIR/js/)
Needs Debian's python3-matplotlib (run with /usr/bin/python3).
"""
import html
import json
import os
import sys

from report_common import COLOURS, copy_view3d_assets, draw_trajectory, load, plt, view3d_html
LABELS = {"auc_o": "AUC_o", "t_eff_s": "t_eff [s]", "l_eff_m": "L_eff [m]", "n_post": "N_post",
          "c_o": "C_o", "c_s": "C_s", "tokens_k": "Tokens [k]", "c_o_max": "C_o max",
          "c_o_obs": "C_o of observable", "done_share": "completed", "done_t_s": "t_done [s]",
          "done_l_m": "L_done [m]", "done_n_post": "N_post done", "done_c_o": "C_o done", "done_c_s": "C_s done"}
DECIMALS = {"t_eff_s": 0, "l_eff_m": 0, "n_post": 1, "tokens_k": 1, "done_t_s": 0, "done_l_m": 0, "done_n_post": 1}


def coverage_figure(suite, out):
    scenes = suite["scenes"]
    fig, axes = plt.subplots(len(scenes), 2, figsize=(11, 3.2 * len(scenes)), squeeze=False)
    for row, sc in enumerate(scenes):
        t = sc["grid_s"]
        for col, (key, title) in enumerate([("c_o", "object-surface coverage $C_o$"), ("c_s", "scene coverage $C_s$")]):
            ax = axes[row][col]
            for m in sc["methods"]:
                if m["runs"] == 0:
                    continue
                mean, std = m["mean_" + key], m["std_" + key]
                c = COLOURS.get(m["method"], None)
                ax.plot(t, mean, color=c, lw=1.6, label=f'{m["method"]} (n={m["runs"]})')
                ax.fill_between(t, [a - b for a, b in zip(mean, std)], [a + b for a, b in zip(mean, std)],
                                color=c, alpha=0.15, lw=0)
            ax.set_xlim(0, sc["horizon_s"])
            ax.set_ylim(0, 1)
            ax.set_title(f'{sc["scene"]}: {title}', fontsize=10)
            ax.set_xlabel("time [s]")
            ax.grid(alpha=0.3)
            if row == 0 and col == 0:
                ax.legend(fontsize=7, loc="lower right")
    fig.suptitle("Coverage over time: mean ± 1σ over seeds, runs held at their final value up to T", fontsize=11)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def trajectory_figure(suite, out):
    scenes = suite["scenes"]
    methods = [m["method"] for m in scenes[0]["methods"]] if scenes else []
    fig, axes = plt.subplots(len(scenes), len(methods), figsize=(2.6 * len(methods), 2.9 * len(scenes)), squeeze=False)
    for row, sc in enumerate(scenes):
        for col, m in enumerate(sc["methods"]):
            ax = axes[row][col]
            ax.set_xticks([])
            ax.set_yticks([])
            ax.set_title(f'{sc["scene"]}\n{m["method"]}', fontsize=8)
            path = os.path.join(m["median_run_dir"], "trajectory.json") if m["median_run_dir"] else ""
            if not path or not os.path.exists(path):
                ax.text(0.5, 0.5, "no run", ha="center", va="center", transform=ax.transAxes)
                continue
            draw_trajectory(ax, load(path), COLOURS.get(m["method"], "tab:blue"))
    fig.suptitle("Median-$C_o$ run per method\nblack: targets, red stars: postures, green: start", fontsize=9)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def fmt(v, metric):
    return "--" if v is None else f"{v:.{DECIMALS.get(metric, 2)}f}"


def table_html(table):
    metrics = table["metrics"]
    head = "".join(f"<th>{LABELS.get(m, m)}</th>" for m in metrics)
    rows = []
    for scene, entries in table["scenes"].items():
        for method, row in entries.items():
            if method == "horizon_s":
                continue
            cells = []
            for m in metrics:
                c = row[m]
                ours = "--" if c["mean"] is None else f'{fmt(c["mean"], m)} ± {fmt(c["std"], m)}'
                paper = "" if c["paper"] is None else f'<br><small>paper {fmt(c["paper"][0], m)} ± {fmt(c["paper"][1], m)}'
                if c["diff"] is not None:
                    paper += f' (Δ {"+" if c["diff"] >= 0 else ""}{fmt(c["diff"], m)})'
                if paper:
                    paper += "</small>"
                cells.append(f"<td>{ours}{paper}</td>")
            rows.append(f'<tr><td>{html.escape(scene)}<br><small>T = {entries["horizon_s"]:.0f} s</small></td>'
                        f'<td>{html.escape(method)}</td><td>{row["runs"]} ({row["finished"]})</td>{"".join(cells)}</tr>')
    return (f'<table><tr><th>scene</th><th>method</th><th>runs (finished)</th>{head}</tr>{"".join(rows)}</table>')


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    d = sys.argv[1]
    paper = load(sys.argv[2]) if len(sys.argv) > 2 and os.path.exists(sys.argv[2]) else {}
    suite = load(os.path.join(d, "suite.json"))
    coverage_figure(suite, os.path.join(d, "fig_coverage.png"))
    trajectory_figure(suite, os.path.join(d, "fig_trajectories.png"))
    run_info = load(os.path.join(d, "bench_run.json")) if os.path.exists(os.path.join(d, "bench_run.json")) else {}
    providers = set()
    for r in suite["runs"]:
        mpath = os.path.join(r["dir"], "metrics.json")
        if os.path.exists(mpath):
            v = load(mpath).get("vlm")
            if v:
                providers.add(v["provider"] + ("" if v["provider_is_model"] else " — rules, not a model"))
    parts = ["<!doctype html><html><head><meta charset='utf-8'><title>POSE benchmark suite</title><style>",
             "body{font-family:sans-serif;max-width:1400px;margin:auto;padding:1em}",
             "table{border-collapse:collapse;font-size:13px;margin:1em 0}td,th{border:1px solid #ccc;padding:3px 6px;"
             "text-align:right}td:nth-child(-n+2){text-align:left}img{max-width:100%}</style></head><body>",
             "<h1>POSE benchmark suite (paper Tables I–II)</h1>",
             f"<p>{len(suite['runs'])} runs; "
             f"{html.escape(json.dumps(run_info))}</p>",
             "<p>VLM verdicts: " + (html.escape("; ".join(sorted(providers))) if providers else "none") + "</p>"]
    for name, title in [("table1.json", "Table I: benchmark"), ("table2.json", "Table II: ablation"),
                        ("table3.json", "Table III: the paper's cutoff (as in Tables I–II) and the planner's own "
                                        "completion (no frontier and no semantic viewpoint left)")]:
        p = os.path.join(d, name)
        if os.path.exists(p):
            parts.append(f"<h2>{title}</h2>" + table_html(load(p)))
    if paper.get("source"):
        parts.append(f"<p><small>Paper values: {html.escape(paper['source'])}</small></p>")
    parts.append("<h2>Coverage over time</h2><img src='fig_coverage.png'>")
    parts.append("<h2>Trajectories</h2><img src='fig_trajectories.png'>")
    views = []
    for sc in suite["scenes"]:
        for m in sc["methods"]:
            data = os.path.join(m["median_run_dir"], "view3d_data.js") if m["median_run_dir"] else ""
            if data and os.path.exists(data):
                views.append((f'{sc["scene"]} / {m["method"]} (median-C_o run)', os.path.relpath(data, d)))
    if views and copy_view3d_assets(d):
        parts.append(view3d_html(views))
    parts.append("<h2>Runs</h2><table><tr><th>scene</th><th>method</th><th>seed</th><th>end</th><th>t_eff</th>"
                 "<th>C_o</th><th>N_post</th><th>C_o max</th><th>completion</th><th>t_done</th><th>C_o done</th>"
                 "<th>folder</th></tr>")
    for r in suite["runs"]:
        rel = os.path.relpath(r["dir"], d)
        c = r.get("completion")
        done = ("--", "--", "--") if not c else ("reached" if c["reached"] else "not reached", f"{c['t_s']:.0f}",
                                                 f"{c['c_o']:.3f}")
        cmax = "--" if r.get("c_o_max") is None else f"{r['c_o_max']:.3f}"
        parts.append(f"<tr><td>{r['scene']}</td><td>{r['method']}</td><td>{r['seed']}</td><td>{r['end_reason']}</td>"
                     f"<td>{r['t_eff_s']:.0f}</td><td>{r['c_o']:.3f}</td><td>{r['n_post']}</td><td>{cmax}</td>"
                     f"<td>{done[0]}</td><td>{done[1]}</td><td>{done[2]}</td>"
                     f"<td><a href='{html.escape(rel)}/metrics.json'>{html.escape(rel)}</a></td></tr>")
    parts.append("</table></body></html>")
    with open(os.path.join(d, "report.html"), "w") as f:
        f.write("\n".join(parts))
    print(f"suite_report: wrote {d}/fig_coverage.png, fig_trajectories.png, report.html")


if __name__ == "__main__":
    main()
