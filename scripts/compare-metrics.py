#!/usr/bin/env python3
"""Behaviour equality of missions: compares metrics.json files with the compute block aside.

  compare-metrics.py A.json B.json            two runs
  compare-metrics.py DIR_A DIR_B              every metrics.json under DIR_A against the same
                                              relative path under DIR_B

Exit 0 when every pair is equal (compute block and wall-clock fields aside), 1 otherwise,
listing the first differing keys of each pair. The comparison is exact: a behaviour-
preserving change must give the same numbers, not close ones.
"""
import json
import pathlib
import sys

IGNORED = {"compute"}


def strip(j):
    return {k: v for k, v in j.items() if k not in IGNORED}


def diff(a, b, path="", out=None, limit=12):
    out = [] if out is None else out
    if len(out) >= limit:
        return out
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            if k not in a or k not in b:
                out.append(f"{path}/{k}: only in {'B' if k not in a else 'A'}")
            else:
                diff(a[k], b[k], f"{path}/{k}", out, limit)
    elif isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            out.append(f"{path}: {len(a)} vs {len(b)} items")
        for i, (x, y) in enumerate(zip(a, b)):
            diff(x, y, f"{path}[{i}]", out, limit)
            if len(out) >= limit:
                break
    elif a != b:
        out.append(f"{path}: {a!r} vs {b!r}")
    return out


def pairs(a, b):
    a, b = pathlib.Path(a), pathlib.Path(b)
    if a.is_file():
        return [(a, b)]
    return [(p, b / p.relative_to(a)) for p in sorted(a.rglob("metrics.json"))]


def main():
    if len(sys.argv) != 3:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    bad = 0
    ps = pairs(sys.argv[1], sys.argv[2])
    if not ps:
        print(f"no metrics.json under {sys.argv[1]}", file=sys.stderr)
        return 2
    for pa, pb in ps:
        if not pb.exists():
            print(f"MISSING {pb}")
            bad += 1
            continue
        d = diff(strip(json.loads(pa.read_text())), strip(json.loads(pb.read_text())))
        if d:
            bad += 1
            print(f"DIFFER {pa} vs {pb}")
            for line in d:
                print("   ", line)
        else:
            print(f"same   {pa}")
    print(f"{len(ps) - bad}/{len(ps)} equal")
    return 0 if bad == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
