#!/usr/bin/env python3
"""Builds the planner's tour-problem corpus from POSE_TSP_DUMP folders.

Each folder holds the tsp_<pid>.txt files one mission wrote with POSE_TSP_DUMP=FOLDER; the
folder's name (e.g. warehouse_1) names the mission. Problems the solver hands to Held-Karp
(n <= MIN_N - 1, solved exactly) are dropped: they say nothing about the iteration budget.

  bench/scripts/make_tsp_corpus.py OUT.txt DUMP_DIR... [--min-n 13] [--note TEXT]

The format is documented in engine/include/pose/planning/tsp/tsp_corpus.hpp.
"""
import argparse
import os
import sys


def problems(path):
    """Yields (header fields, text lines) per problem of one dump file."""
    with open(path) as f:
        lines = f.read().split("\n")
    if not lines or not lines[0].startswith("POSE-TSP-CORPUS 1"):
        sys.exit(f"{path}: not a POSE-TSP-CORPUS 1 file")
    k = 1
    while k < len(lines):
        line = lines[k]
        if not line.startswith("problem "):
            k += 1
            continue
        fields = line.split()
        n = int(fields[2])
        yield fields, lines[k + 1:k + 2 + n]  # the warm line and n rows
        k += 2 + n


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out")
    ap.add_argument("dumps", nargs="+")
    ap.add_argument("--min-n", type=int, default=13)
    ap.add_argument("--note", default="")
    args = ap.parse_args()
    kept, seen, sizes = [], 0, []
    for folder in args.dumps:
        mission = os.path.basename(os.path.normpath(folder))
        index = 0
        for name in sorted(os.listdir(folder)):
            if not name.endswith(".txt"):
                continue
            for fields, body in problems(os.path.join(folder, name)):
                seen += 1
                if int(fields[2]) < args.min_n:
                    continue
                fields[1] = f"{mission}_{index}"
                index += 1
                sizes.append(int(fields[2]))
                kept.append(" ".join(fields) + "\n" + "\n".join(body) + "\n")
    with open(args.out, "w") as out:
        out.write("POSE-TSP-CORPUS 1\n")
        out.write(f"# Planner tour problems (ExplorationPlanner::plan, POSE_TSP_DUMP), n >= {args.min_n}:\n")
        out.write(f"# {len(kept)} of {seen} dumped cycles, n {min(sizes)}..{max(sizes)}. {args.note}\n")
        for text in kept:
            out.write(text)
    print(f"{args.out}: {len(kept)} of {seen} problems, n {min(sizes)}..{max(sizes)}")


if __name__ == "__main__":
    main()
