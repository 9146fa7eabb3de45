#!/usr/bin/python3
"""The 3D report's data file (view3d_data.js) against the mission's own outputs.

usage: check_report_data.py RUN_DIR
Decodes view3d_data.js as the viewer does (JSON after `window.POSE_VIEW3D = `, buffers
base64 -> zlib -> little-endian arrays) and checks that its driven track has the mission's
length at every metrics sample (so L_eff too), that its postures are the mission's (N_post
at t_eff), and that its objects and visited viewpoints are the run's. Exits 1 on a mismatch.
"""
import base64
import json
import math
import os
import struct
import sys
import zlib

TYPES = {"int32": "i", "uint16": "H", "float32": "f", "float64": "d"}
TOLERANCE_M = 1e-6


def buffer(b):
    assert b["encoding"] == "deflate-base64", b["encoding"]
    raw = zlib.decompress(base64.b64decode(b["data"]))
    n = b["count"] * b["components"]
    values = struct.unpack("<%d%s" % (n, TYPES[b["type"]]), raw)
    return [values[k:k + b["components"]] for k in range(0, n, b["components"])]


def length_until(track, t):
    """Length of the track's (x, y) polyline from its start to time t (linear within a segment)."""
    total = 0.0
    for (t0, x0, y0, *_), (t1, x1, y1, *_) in zip(track, track[1:]):
        if t0 >= t:
            break
        s = 1.0 if t1 <= t or t1 == t0 else (t - t0) / (t1 - t0)
        total += s * math.hypot(x1 - x0, y1 - y0)
    return total


def main():
    d = sys.argv[1]
    text = open(os.path.join(d, "view3d_data.js")).read()
    prefix = "window.POSE_VIEW3D = "
    data = json.loads(text[text.index(prefix) + len(prefix):text.rindex(";")])
    metrics = json.load(open(os.path.join(d, "metrics.json")))
    trajectory = json.load(open(os.path.join(d, "trajectory.json")))
    failures = []

    def check(ok, what):
        if not ok:
            failures.append(what)

    check(data["format"] == "pose-view3d" and data["version"] == 1, "format")
    track = buffer(data["buffers"]["track"])
    check(len(track) > 1, "track has %d points" % len(track))
    check(all(a[0] <= b[0] for a, b in zip(track, track[1:])), "track not in time order")
    series = metrics["timeseries"]
    worst = 0.0
    for s in series:
        worst = max(worst, abs(length_until(track, s["t"]) - s["dist_m"]))
    check(worst < TOLERANCE_M, "track length differs from dist_m by up to %.3g m" % worst)
    # L_eff and N_post come from the sample at (or just before) t_eff.
    k = max(i for i, s in enumerate(series) if s["t"] <= metrics["t_eff_s"] + 1e-9)
    l_eff = length_until(track, series[k]["t"])
    check(abs(l_eff - metrics["l_eff_m"]) < TOLERANCE_M, "L_eff %.6f m, the track gives %.6f m" % (metrics["l_eff_m"], l_eff))
    check(data["l_eff_m"] == metrics["l_eff_m"] and data["n_post"] == metrics["n_post"], "summary fields")
    postures = data["postures"]
    check(len(postures) == len(trajectory["postures"]), "%d postures, trajectory.json has %d" % (len(postures), len(trajectory["postures"])))
    n_post = sum(1 for p in postures if p["t"] <= series[k]["t"] + 1e-9)
    check(n_post == metrics["n_post"], "N_post %d, the data's postures by t_eff: %d" % (metrics["n_post"], n_post))
    # Each posture lies on the track at its time.
    for p in postures:
        at = [q for q in track if abs(q[0] - p["t"]) < 1e-9]
        check(any(abs(q[1] - p["x"]) < 1e-9 and abs(q[2] - p["y"]) < 1e-9 for q in at), "posture at t %.1f is off the track" % p["t"])
    voxels = buffer(data["buffers"]["voxels"])
    owners = buffer(data["buffers"]["voxel_object"])
    check(len(voxels) == len(owners) and len(voxels) > 1000, "%d voxels, %d owners" % (len(voxels), len(owners)))
    check(all(0 <= o[0] <= len(data["objects"]) for o in owners), "voxel owner out of range")
    objects = json.load(open(os.path.join(d, "objects.json")))
    n_objects = len(objects["objects"]) if isinstance(objects, dict) else len(objects)
    check(len(data["objects"]) == n_objects, "%d objects, objects.json has %d" % (len(data["objects"]), n_objects))
    events = open(os.path.join(d, "events.log")).read()
    visits = events.count("observed from semantic viewpoint")
    marks = data["viewpoints"]
    check(sum(1 for m in marks if m["status"] == "visited") == visits, "visited viewpoints differ from events.log")
    check(any(m["status"] == "pruned" for m in marks), "a pose mission prunes viewpoints")
    check(set(m["status"] for m in marks) <= {"visited", "kept", "pruned"}, "unknown viewpoint status")
    print("%s: %d track points, %d postures, %d voxels, %d objects, %d viewpoint marks; worst length error %.2g m"
          % (d, len(track), len(postures), len(voxels), len(data["objects"]), len(marks), worst))
    for f in failures:
        print("FAIL: " + f, file=sys.stderr)
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()
