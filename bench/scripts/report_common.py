"""Pieces shared by the suite report and the single-run report (matplotlib, Agg)."""
import json
import math

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402,F401  (re-exported)

COLOURS = {
    "sedem": "#1f77b4", "sedem-5dof": "#ff7f0e", "vlm-at-arrival": "#2ca02c", "pose": "#d62728",
    "pose-wo-vp": "#9467bd", "pose-wo-ps": "#8c564b", "pose-wo-aa": "#e377c2",
}


def load(path):
    with open(path) as f:
        return json.load(f)


def draw_trajectory(ax, tr, colour, arrows=False):
    """Top-down: scene outline, objects (targets black), path, start (green), postures (red stars)."""
    sx, sy = tr["size_m"]
    ax.add_patch(plt.Rectangle((0, 0), sx, sy, fill=False, color="0.3", lw=1))
    for o in tr["objects"]:
        (x0, y0), (x1, y1) = o["min"], o["max"]
        ax.add_patch(plt.Rectangle((x0, y0), x1 - x0, y1 - y0, color="black" if o["target"] else "0.8",
                                   lw=0, zorder=1 if o["target"] else 0))
    if tr["path"]:
        xs, ys = zip(*tr["path"])
        ax.plot(xs, ys, color=colour, lw=0.9, zorder=2)
        ax.plot(xs[0], ys[0], "o", color="green", ms=4, zorder=3)
    if tr["postures"]:
        ax.plot([p["x"] for p in tr["postures"]], [p["y"] for p in tr["postures"]], "*", color="red", ms=6, zorder=4)
        if arrows:  # heading of each posture, labelled with its pitch/roll in degrees
            for p in tr["postures"]:
                ax.annotate("", xy=(p["x"] + 0.8 * math.cos(p["yaw"]), p["y"] + 0.8 * math.sin(p["yaw"])),
                            xytext=(p["x"], p["y"]), arrowprops=dict(arrowstyle="->", color="red", lw=0.8), zorder=5)
                ax.text(p["x"] + 0.2, p["y"] - 0.6, f'{math.degrees(p["pitch"]):+.0f}/{math.degrees(p["roll"]):+.0f}',
                        fontsize=5, color="darkred", zorder=6)
    ax.set_xlim(-0.5, sx + 0.5)
    ax.set_ylim(-0.5, sy + 0.5)
    ax.set_aspect("equal")
