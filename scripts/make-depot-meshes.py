#!/usr/bin/env python3
"""Writes the mesh files of the built-in `depot` scene into scenes/meshes/ (committed with
their output; rerun after changing this script):

  depot_stack_low.gltf      pallet + 2 layers of cartons, 1.0 m    (glTF: y up, metres)
  depot_stack_mid.gltf      pallet + 3 layers, one carton missing on top, 1.45 m
  depot_stack_tall.obj      pallet + 4 layers, 1.85 m              (OBJ: z up, metres)
  depot_stack_double.obj    two loaded pallets stacked, 1.75 m
  depot_stack_wrapped.gltf  pallet + one stretch-wrapped block, 1.35 m
  depot_shelf_single.obj    5 shelf bays, 12.0 x 0.9 x 2.4 m, goods on the boards
  depot_shelf_double.obj    the same back to back, 12.0 x 1.8 x 2.4 m
  depot_shelf_short.obj     2 shelf bays, 4.8 x 0.9 x 2.4 m

Every part is a closed box (12 triangles, outward counter-clockwise) of its own (an OBJ `o`,
a glTF mesh), so the ground truth sees each as a solid; cartons touch each other, the deck
and the boards, as goods do. Object frame: x along the pallet's 1.2 m side, base centre at
the origin, z up (written as (x, z, -y) in the glTF files, which are y up by convention).
Shelf goods are drawn from a fixed-seed generator: the output is the same on every run.
Nothing here is fitted to any result.
"""
import base64
import json
import pathlib
import random
import struct
import sys

OUT = pathlib.Path(__file__).resolve().parent.parent / "scenes" / "meshes"

# The 12 triangles of a box over the corners of box(), counter-clockwise seen from outside.
FACES = [(0, 2, 1), (0, 3, 2), (4, 5, 6), (4, 6, 7), (0, 1, 5), (0, 5, 4),
         (1, 2, 6), (1, 6, 5), (2, 3, 7), (2, 7, 6), (3, 0, 4), (3, 4, 7)]


def box(lo, hi):
    """The 8 corners of an axis-aligned box: bottom (z = lo) counter-clockwise, then top."""
    (x0, y0, z0), (x1, y1, z1) = lo, hi
    return [(x0, y0, z0), (x1, y0, z0), (x1, y1, z0), (x0, y1, z0),
            (x0, y0, z1), (x1, y0, z1), (x1, y1, z1), (x0, y1, z1)]


def centred(cx, cy, z0, sx, sy, sz):
    return box((cx - sx / 2, cy - sy / 2, z0), (cx + sx / 2, cy + sy / 2, z0 + sz))


def pallet(z0=0.0):
    """A 1.2 x 0.8 m pallet, 0.15 m: three runners on the floor and the deck on them."""
    parts = [centred(0, y, z0, 1.2, 0.1, 0.1) for y in (-0.35, 0.0, 0.35)]
    parts.append(centred(0, 0, z0 + 0.1, 1.2, 0.8, 0.05))
    return parts, z0 + 0.15


def carton_layer(z0, height, nx=3, ny=2, missing=()):
    """nx x ny cartons filling the 1.2 x 0.8 deck, touching each other."""
    sx, sy = 1.2 / nx, 0.8 / ny
    parts = []
    for i in range(nx):
        for j in range(ny):
            if (i, j) in missing:
                continue
            parts.append(centred(-0.6 + sx * (i + 0.5), -0.4 + sy * (j + 0.5), z0, sx, sy, height))
    return parts, z0 + height


def stack(layers, z0=0.0):
    """A pallet with carton layers [(height, nx, ny, missing), ...]."""
    parts, z = pallet(z0)
    for height, nx, ny, missing in layers:
        more, z = carton_layer(z, height, nx, ny, missing)
        parts += more
    return parts, z


def shelf(bays, depth, rng):
    """A row of shelf bays along x (2.4 m each, centred on the origin): posts, four boards,
    and goods standing on the lower three boards (touching them and each other)."""
    parts = []
    length = 2.4 * bays
    x0 = -length / 2
    boards = (0.10, 0.85, 1.60, 2.35)
    for b in range(bays + 1):
        for y in (-depth / 2 + 0.04, depth / 2 - 0.04):
            parts.append(centred(x0 + 2.4 * b + (0.04 if b == 0 else -0.04 if b == bays else 0.0), y, 0.0,
                                 0.08, 0.08, 2.40))
    for z in boards:
        parts.append(centred(0.0, 0.0, z, length, depth, 0.04))
    for b in range(bays):
        for level, z in enumerate(boards[:3]):
            top = z + 0.04
            clearance = boards[level + 1] - top
            x = x0 + 2.4 * b + 0.1
            while x < x0 + 2.4 * (b + 1) - 0.5:
                w = rng.choice((0.4, 0.5, 0.6))
                h = min(clearance - 0.1, rng.choice((0.3, 0.4, 0.5, 0.6)))
                d = depth - 0.2 if rng.random() < 0.6 else (depth - 0.2) / 2
                y = 0.0 if d > depth / 2 else rng.choice((-1, 1)) * d / 2
                if rng.random() < 0.8:  # some gaps on the boards
                    parts.append(centred(x + w / 2, y, top, w, d, h))
                x += w + (0.0 if rng.random() < 0.5 else 0.1)  # touching or a hand's width apart
    return parts


def write_obj(path, parts, comment):
    lines = [f"# {comment}", "# written by scripts/make-depot-meshes.py; z up, metres"]
    base = 1
    for k, corners in enumerate(parts):
        lines.append(f"o part_{k}")
        lines += [f"v {x:.4f} {y:.4f} {z:.4f}" for x, y, z in corners]
        lines += [f"f {base + a} {base + b} {base + c}" for a, b, c in FACES]
        base += 8
    path.write_text("\n".join(lines) + "\n")


def write_gltf(path, parts, comment):
    """glTF 2.0, y up: (x, y, z) of the z-up frame is written as (x, z, -y)."""
    blob = bytearray()
    accessors, views, meshes = [], [], []
    for corners in parts:
        yup = [(x, z, -y) for x, y, z in corners]
        pos_offset = len(blob)
        for p in yup:
            blob += struct.pack("<3f", *p)
        idx_offset = len(blob)
        for face in FACES:
            blob += struct.pack("<3H", *face)
        views.append({"buffer": 0, "byteOffset": pos_offset, "byteLength": 96, "target": 34962})
        views.append({"buffer": 0, "byteOffset": idx_offset, "byteLength": 72, "target": 34963})
        lo = [min(p[i] for p in yup) for i in range(3)]
        hi = [max(p[i] for p in yup) for i in range(3)]
        accessors.append({"bufferView": len(views) - 2, "componentType": 5126, "count": 8, "type": "VEC3",
                          "min": lo, "max": hi})
        accessors.append({"bufferView": len(views) - 1, "componentType": 5123, "count": 36, "type": "SCALAR"})
        meshes.append({"primitives": [{"attributes": {"POSITION": len(accessors) - 2}, "indices": len(accessors) - 1}]})
    doc = {
        "asset": {"version": "2.0", "generator": "scripts/make-depot-meshes.py", "extras": {"note": comment}},
        "scene": 0,
        "scenes": [{"nodes": list(range(len(meshes)))}],
        "nodes": [{"mesh": k} for k in range(len(meshes))],
        "meshes": meshes,
        "accessors": accessors,
        "bufferViews": views,
        "buffers": [{"byteLength": len(blob),
                     "uri": "data:application/octet-stream;base64," + base64.b64encode(bytes(blob)).decode()}],
    }
    path.write_text(json.dumps(doc, indent=1) + "\n")


def main():
    OUT.mkdir(parents=True, exist_ok=True)
    rng = random.Random(20261215)
    files = {
        "depot_stack_low.gltf": (stack([(0.45, 3, 2, ()), (0.40, 3, 2, ())]), "pallet, 2 carton layers"),
        "depot_stack_mid.gltf": (stack([(0.45, 3, 2, ()), (0.45, 3, 2, ()), (0.40, 3, 2, ((2, 1),))]),
                                 "pallet, 3 carton layers, one carton missing on top"),
        "depot_stack_tall.obj": (stack([(0.45, 3, 2, ()), (0.45, 2, 2, ()), (0.40, 3, 2, ()), (0.40, 2, 2, ((0, 0),))]),
                                 "pallet, 4 carton layers"),
        "depot_stack_wrapped.gltf": (stack([(1.20, 1, 1, ())]), "pallet, one stretch-wrapped block"),
    }
    lower, z = stack([(0.35, 2, 2, ()), (0.35, 2, 2, ())])
    upper, z = stack([(0.40, 3, 2, ()), (0.35, 3, 2, ((1, 0),))], z0=z)
    files["depot_stack_double.obj"] = ((lower + upper, z), "two loaded pallets stacked")
    for name, ((parts, top), comment) in files.items():
        (write_gltf if name.endswith(".gltf") else write_obj)(OUT / name, parts, f"{comment}, {top:.2f} m")
    write_obj(OUT / "depot_shelf_single.obj", shelf(5, 0.9, rng), "5 shelf bays, 12.0 x 0.9 x 2.4 m")
    write_obj(OUT / "depot_shelf_double.obj", shelf(5, 1.8, rng), "5 shelf bays back to back, 12.0 x 1.8 x 2.4 m")
    write_obj(OUT / "depot_shelf_short.obj", shelf(2, 0.9, rng), "2 shelf bays, 4.8 x 0.9 x 2.4 m")
    print(f"wrote {len(files) + 3} files into {OUT}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
