#!/usr/bin/python3
"""Report of one mission folder (pose sim / pose robot / pose demo output).

usage: run_report.py DIR [PAPER_JSON]
writes DIR/coverage.png, DIR/trajectory.png and DIR/report.html (with the 3D view of
DIR/view3d_data.js: three.js and the viewer are copied into DIR/js/); prints a summary table
(with the paper's Table I/II row for the same scene and method when PAPER_JSON has one).
Needs Debian's python3-matplotlib (run with /usr/bin/python3).
"""
import glob
import html
import os
import sys

from report_common import COLOURS, copy_view3d_assets, draw_trajectory, load, plt, view3d_html

ROWS = [("t_eff_s", "t_eff [s]", "{:.0f}"), ("l_eff_m", "L_eff [m]", "{:.1f}"), ("n_post", "N_post", "{:.0f}"),
        ("c_o", "C_o", "{:.3f}"), ("c_s", "C_s", "{:.3f}"), ("tokens_k", "Tokens [k]", "{:.1f}"),
        ("auc_o_own", "AUC_o (own t_eff)", "{:.3f}")]


def paper_row(paper, scene, method):
    for table in ("table1", "table2"):
        row = paper.get(table, {}).get(scene, {}).get(method)
        if row:
            return table, row
    return None, None


def coverage_figure(m, out):
    done = m.get("completion")
    ts = m["timeseries"] + (done["timeseries_after_cutoff"] if done else [])
    t = [s["t"] for s in ts]
    fig, ax = plt.subplots(figsize=(7, 3.2))
    ax.plot(t, [s["c_o"] for s in ts], color="#d62728", lw=1.6, label="object-surface coverage $C_o$")
    ax.plot(t, [s["c_s"] for s in ts], color="#1f77b4", lw=1.6, label="scene coverage $C_s$")
    ax.axvline(m["t_eff_s"], color="0.4", ls="--", lw=1, label=f'paper\'s cutoff t_eff = {m["t_eff_s"]:.0f} s')
    if done:
        ax.axvline(done["t_s"], color="#2ca02c", ls=":", lw=1.2,
                   label=f'planner\'s completion {done["t_s"]:.0f} s' + ("" if done["reached"] else " (not reached)"))
    if m.get("c_o_max") is not None:
        ax.axhline(m["c_o_max"], color="#d62728", ls=":", lw=0.8, label=f'C_o max = {m["c_o_max"]:.2f}')
    ax.set_ylim(0, 1)
    ax.set_xlim(0, max(t) if t else 1)
    ax.set_xlabel("time [s]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="lower right")
    ax.set_title(f'{m["scene"]}, {m["method"]}, seed {m["seed"]}', fontsize=10)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def ends_rows(m, done):
    """(label, at the paper's cutoff, at the planner's completion) rows; empty without completion."""
    if not done:
        return []
    f = lambda v, spec: "--" if v is None else spec.format(v)  # noqa: E731
    return [("time [s]", f(m["t_eff_s"], "{:.0f}"), f(done["t_s"], "{:.0f}")),
            ("distance [m]", f(m["l_eff_m"], "{:.1f}"), f(done["l_m"], "{:.1f}")),
            ("postures", f(m["n_post"], "{:.0f}"), f(done["n_post"], "{:.0f}")),
            ("C_o", f(m["c_o"], "{:.3f}"), f(done["c_o"], "{:.3f}")),
            ("C_o of observable", f(m.get("c_o_observable"), "{:.3f}"), f(done.get("c_o_observable"), "{:.3f}")),
            ("C_s", f(m["c_s"], "{:.3f}"), f(done["c_s"], "{:.3f}")),
            ("C_o max (bound)", f(m.get("c_o_max"), "{:.3f}"), f(m.get("c_o_max"), "{:.3f}"))]


def trajectory_figure(tr, method, out):
    fig, ax = plt.subplots(figsize=(6.5, 6.5))
    draw_trajectory(ax, tr, COLOURS.get(method, "tab:blue"), arrows=True)
    ax.set_title("top-down trajectory: black targets, red stars postures (heading, pitch/roll deg), green start",
                 fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    d = sys.argv[1]
    paper = load(sys.argv[2]) if len(sys.argv) > 2 and os.path.exists(sys.argv[2]) else {}
    m = load(os.path.join(d, "metrics.json"))
    coverage_figure(m, os.path.join(d, "coverage.png"))
    tr_path = os.path.join(d, "trajectory.json")
    if os.path.exists(tr_path):
        trajectory_figure(load(tr_path), m["method"], os.path.join(d, "trajectory.png"))
    table, prow = paper_row(paper, m["scene"], m["method"])

    # Summary on the terminal.
    print(f'\n  {m["scene"]} / {m["method"]} / seed {m["seed"]}: {m["end_reason"]}'
          f'{" (finished by the termination rule)" if m["finished"] else ""}')
    print(f'  {"metric":<20}{"this run":>12}{"paper (mean ± std)":>24}')
    for key, label, f in ROWS:
        v = m.get(key)
        ours = "--" if v is None else f.format(v)
        p = prow.get(key) if prow and key in prow else None
        ps = "" if p is None else f"{f.format(p[0])} ± {f.format(p[1])}"
        print(f"  {label:<20}{ours:>12}{ps:>24}")
    if prow:
        print(f'  (paper: {"Table I" if table == "table1" else "Table II"}, {m["scene"]}, {m["method"]}; '
              "AUC_o there is over a common horizon across methods, not comparable to one run's own)")
    done = m.get("completion")
    ends = ends_rows(m, done)
    if ends:
        print(f'\n  {"both ends":<20}{"paper cutoff":>14}{"completion":>14}')
        for label, a, b in ends:
            print(f"  {label:<20}{a:>14}{b:>14}")
        print(f'  (completion: {done["end_reason"]}{"" if done["reached"] else ", not reached"}; '
              f'C_o max, the scene\'s bound: {m.get("c_o_max", float("nan")):.3f})')
    vlm = m.get("vlm")
    if vlm:
        print(f'  VLM: {vlm["provider"]}; '
              f'{vlm["consults"]} consults, {vlm["heartbeats"]} heartbeats, {vlm["arrivals"]} arrival calls, {vlm["failed_calls"]} failed')

    # The page.
    rows = []
    for key, label, f in ROWS:
        v = m.get(key)
        p = prow.get(key) if prow and key in prow else None
        rows.append(f"<tr><td>{label}</td><td>{'--' if v is None else f.format(v)}</td>"
                    f"<td>{'' if p is None else f.format(p[0]) + ' ± ' + f.format(p[1])}</td></tr>")
    frames = sorted(glob.glob(os.path.join(d, "frames", "obs_*_rgb.png")))[:6]
    plys = sorted(os.path.basename(p) for p in glob.glob(os.path.join(d, "*.ply")))
    parts = ["<!doctype html><html><head><meta charset='utf-8'><title>POSE mission report</title><style>",
             "body{font-family:sans-serif;max-width:1100px;margin:auto;padding:1em}",
             "table{border-collapse:collapse;font-size:14px}td,th{border:1px solid #ccc;padding:3px 8px}",
             "img{max-width:100%}.frames img{width:32%;margin:0.3%}</style></head><body>",
             f'<h1>POSE mission: {html.escape(m["scene"])}, method {html.escape(m["method"])}, seed {m["seed"]}</h1>',
             f'<p>End: <b>{html.escape(m["end_reason"])}</b>'
             f'{" (termination rule)" if m["finished"] else ""}; collisions cut short: {m.get("collisions", 0)}. '
             f'C_o from {html.escape(m.get("c_o_source", "?"))}.</p>',
             "<h2>Summary</h2><table><tr><th>metric</th><th>this run</th><th>paper (mean ± std)</th></tr>",
             *rows, "</table>"]
    if ends:
        parts.append("<h2>Both ends</h2><p>The paper's cutoff (C_s > 90 % and &lt; 0.1 points in 30 s; the tables use "
                     "it) and the planner's own completion (no frontier and no semantic viewpoint left; what a real "
                     f"robot does): {html.escape(done['end_reason'])}"
                     f"{'' if done['reached'] else ', not reached'}.</p><table><tr><th></th><th>paper's cutoff</th>"
                     "<th>planner's completion</th></tr>" +
                     "".join(f"<tr><td>{html.escape(l)}</td><td>{a}</td><td>{b}</td></tr>" for l, a, b in ends) +
                     "</table>")
    if prow:
        parts.append(f'<p><small>Paper: {"Table I" if table == "table1" else "Table II"} row for this scene and '
                     "method; its AUC_o is over a horizon common to all methods. "
                     f'{html.escape(paper.get("source", ""))}</small></p>')
    if vlm:
        parts.append(f'<p>VLM provider: {html.escape(vlm["provider"])}; '
                     f'{vlm["sessions"]} sessions, {vlm["consults"]} consults, {vlm["heartbeats"]} heartbeats, '
                     f'{vlm["arrivals"]} arrival calls, {vlm["failed_calls"]} failed; tokens '
                     f'{"estimated" if vlm["tokens_estimated"] else "as reported"}.</p>')
    if os.path.exists(os.path.join(d, "view3d_data.js")) and copy_view3d_assets(d):
        parts.append(view3d_html([(f'{m["scene"]} / {m["method"]} / seed {m["seed"]}', "view3d_data.js")]))
    parts.append("<h2>Coverage over time</h2><img src='coverage.png'>")
    if os.path.exists(os.path.join(d, "trajectory.png")):
        parts.append("<h2>Trajectory and postures</h2><img src='trajectory.png'>")
    if os.path.exists(os.path.join(d, "topdown.png")):
        parts.append("<h2>Map (top-down)</h2><img src='topdown.png'>")
    if frames:
        parts.append("<h2>Posture observations (first panoramas)</h2><div class='frames'>" +
                     "".join(f"<img src='{html.escape(os.path.relpath(p, d))}'>" for p in frames) + "</div>")
    links = [f"<a href='{p}'>{p}</a>" for p in ["metrics.json", "timeseries.csv", "events.log", "objects.json",
                                                  "mission.mcap", *plys]
             if os.path.exists(os.path.join(d, p))]
    parts.append("<h2>Files</h2><p>" + " · ".join(links) + "</p>")
    if os.path.exists(os.path.join(d, "mission.mcap")):
        parts.append("<p><small>mission.mcap: the recording (scans, panoramas, poses, objects, planner events); "
                     "open it in Foxglove (app.foxglove.dev or the desktop app: Open local file).</small></p>")
    parts.append("</body></html>")
    with open(os.path.join(d, "report.html"), "w") as f:
        f.write("\n".join(parts))
    print(f"\nrun_report: wrote {d}/report.html, coverage.png, trajectory.png")


if __name__ == "__main__":
    main()
