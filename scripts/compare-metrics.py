#!/usr/bin/env python3
"""Behaviour equality of missions: compares metrics.json files with the compute block aside.

  compare-metrics.py A.json B.json            two runs
  compare-metrics.py DIR_A DIR_B              every metrics.json under DIR_A against the same
                                              relative path under DIR_B
  --ignore-new-keys                           keys only B has (at any depth) are not a
                                              difference: B may add to the contract

Exit 0 when every pair is equal (compute block and wall-clock fields aside), 1 otherwise,
listing the first differing keys of each pair. The comparison is exact: a behaviour-
preserving change must give the same numbers, not close ones. With --ignore-new-keys the
keys B added are listed once per pair ("new in B").
"""
import json
import re
import pathlib
import sys

IGNORED = {"compute"}


def strip(j):
    return {k: v for k, v in j.items() if k not in IGNORED}


def diff(a, b, path="", out=None, limit=12, new_keys=None):
    out = [] if out is None else out
    if len(out) >= limit:
        return out
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            if k not in a and new_keys is not None:
                new_keys.add(re.sub(r"\[\d+\]", "[]", f"{path}/{k}"))
            elif k not in a or k not in b:
                out.append(f"{path}/{k}: only in {'B' if k not in a else 'A'}")
            else:
                diff(a[k], b[k], f"{path}/{k}", out, limit, new_keys)
    elif isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            out.append(f"{path}: {len(a)} vs {len(b)} items")
        for i, (x, y) in enumerate(zip(a, b)):
            diff(x, y, f"{path}[{i}]", out, limit, new_keys)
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
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    flags = [a for a in sys.argv[1:] if a.startswith("--")]
    if len(args) != 2 or any(f != "--ignore-new-keys" for f in flags):
        print(__doc__.strip(), file=sys.stderr)
        return 2
    ignore_new = "--ignore-new-keys" in flags
    bad = 0
    ps = pairs(args[0], args[1])
    if not ps:
        print(f"no metrics.json under {args[0]}", file=sys.stderr)
        return 2
    for pa, pb in ps:
        if not pb.exists():
            print(f"MISSING {pb}")
            bad += 1
            continue
        new_keys = set() if ignore_new else None
        d = diff(strip(json.loads(pa.read_text())), strip(json.loads(pb.read_text())), new_keys=new_keys)
        if new_keys:
            print(f"new in B {pb}: {', '.join(sorted(new_keys))}")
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
