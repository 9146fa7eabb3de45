"""Pieces shared by the suite report and the single-run report (matplotlib, Agg)."""
import json
import math
import os
import shutil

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


# The 3D view: three.js r111 from Debian's libjs-three (package `libjs-three`), copied beside
# the report with our viewer so that the folder opens from file:// without network.
THREE_DIR = "/usr/share/javascript/three"
VIEW3D_JS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "view3d", "view3d.js")


def copy_view3d_assets(d):
    """Copies three.min.js, OrbitControls.js and view3d.js into d/js/; False when libjs-three is missing."""
    sources = [os.path.join(THREE_DIR, "three.min.js"),
               os.path.join(THREE_DIR, "examples", "js", "controls", "OrbitControls.js"), VIEW3D_JS]
    if not all(os.path.exists(p) for p in sources):
        print(f"report: no 3D view ({THREE_DIR} missing: install Debian's libjs-three)")
        return False
    os.makedirs(os.path.join(d, "js"), exist_ok=True)
    for p in sources:
        shutil.copyfile(p, os.path.join(d, "js", os.path.basename(p)))
    return True


def view3d_html(choices):
    """The 3D view's section. choices: [(label, relative path of a view3d_data.js)], the first shown."""
    if not choices:
        return ""
    options = "".join(f"<option value='{html_attr(path)}'>{html_attr(label)}</option>" for label, path in choices)
    picker = "" if len(choices) == 1 else f"<p>Run: <select id='view3d-run'>{options}</select></p>"
    return f"""<h2>3D view</h2>{picker}<div id='view3d'></div>
<script src='js/three.min.js'></script><script src='js/OrbitControls.js'></script><script src='js/view3d.js'></script>
<script>
(function () {{
  const box = document.getElementById('view3d'), pick = document.getElementById('view3d-run');
  let view = null, tag = null;
  function show(src) {{
    if (view) view.dispose();
    if (tag) tag.remove();
    window.POSE_VIEW3D = undefined;
    window.POSE_VIEW3D_STATUS = {{ready: false}};
    tag = document.createElement('script');
    tag.src = src;
    tag.onload = async () => {{ view = await POSEView3D.mount(box, window.POSE_VIEW3D); }};
    tag.onerror = () => {{ console.error('view3d: cannot load ' + src); }};
    document.body.appendChild(tag);
  }}
  if (pick) pick.addEventListener('change', () => show(pick.value));
  show({json.dumps(choices[0][1])});
}})();
</script>"""


def html_attr(s):
    return str(s).replace("&", "&amp;").replace("'", "&#39;").replace("<", "&lt;")
