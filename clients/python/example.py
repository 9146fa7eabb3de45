#!/usr/bin/python3
"""Example: open a session, stream one scan of a wall, cast rays at it, solve a TSP.

usage: PYTHONPATH=<build>/python /usr/bin/python3 clients/python/example.py --server HOST:PORT [--token T]
"""
import argparse
import math
import sys

from pose_client import Client, euclidean_costs


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--server", required=True)
    ap.add_argument("--token")
    ap.add_argument("--tls-ca")
    args = ap.parse_args()
    with Client(args.server, token=args.token, root_cert=args.tls_ca) as c:
        s = c.open_session("python-example", bounds=((0, 0, 0), (10, 10, 3)), method="sedem")
        print(f"session {s.session_id} (method {s.method})")
        # A wall at x = 5.05 m seen from (1, 5, 1): 40 x 20 returns, one per voxel.
        origin = (1.0, 5.0, 1.0)
        wall = [(5.05, 3.05 + 0.1 * j, 0.25 + 0.1 * k) for j in range(40) for k in range(20)]
        summary = c.send_points(wall, origin)
        print(f"streamed 1 frame: {summary.frames_accepted} accepted, {summary.points_inserted} points")
        rays = [(origin, (math.cos(a), math.sin(a), 0.0)) for a in (-0.3, 0.0, 0.3, math.pi)]
        for (o, d), (outcome, dist, key) in zip(rays, c.cast_rays(rays)):
            print(f"ray ({d[0]:+.2f}, {d[1]:+.2f}, {d[2]:+.2f}): {outcome:8s} at {dist:5.2f} m, voxel {key}")
        pts = [(0, 0), (3, 0), (3, 4), (0, 4), (1.5, 2)]
        order, cost, optimal = c.solve_tsp(euclidean_costs(pts))
        print(f"tsp: order {order}, cost {cost:.3f}{' (optimal)' if optimal else ''}")
        c.close_session()
    return 0


if __name__ == "__main__":
    sys.exit(main())
