#!/usr/bin/python3
"""The Python client against a real `pose serve` (started here on a free loopback port).

Run by ctest with POSE_BINARY (the pose executable) and PYTHONPATH=<build>/python.
"""
import os
import subprocess
import sys
import tempfile
import time
import unittest

import grpc

from pose_client import Client, body_state, euclidean_costs, pb

HERE = os.path.dirname(os.path.abspath(__file__))


class ServerFixture:
    def __init__(self, *extra):
        self.dir = tempfile.mkdtemp(prefix="pose_py_")
        port_file = os.path.join(self.dir, "port")
        self.proc = subprocess.Popen([os.environ["POSE_BINARY"], "serve", "--listen", "127.0.0.1:0",
                                      "--port-file", port_file, "--grace", "1", *extra],
                                     stderr=open(os.path.join(self.dir, "server.log"), "w"))
        for _ in range(300):
            if os.path.exists(port_file):
                break
            time.sleep(0.05)
        with open(port_file) as f:
            self.target = "127.0.0.1:" + f.read().strip()

    def stop(self):
        self.proc.terminate()
        return self.proc.wait(timeout=30)


class PythonClientTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.server = ServerFixture("--token", "py-token")

    @classmethod
    def tearDownClass(cls):
        assert cls.server.stop() == 0

    def client(self, token="py-token"):
        return Client(self.server.target, token=token, timeout_s=30)

    def test_session_rays_and_tsp(self):
        with self.client() as c:
            s = c.open_session("py-rays", bounds=((0, 0, 0), (10, 10, 3)), method="sedem")
            self.assertEqual(s.robot_name, "py-rays")
            wall = [(5.05, 3.05 + 0.1 * j, 0.25 + 0.1 * k) for j in range(40) for k in range(20)]
            summary = c.send_points(wall, origin=(1.0, 5.0, 1.0))
            self.assertEqual(summary.frames_accepted, 1)
            self.assertEqual(summary.points_inserted, 800)
            hits = c.cast_rays([((1.0, 5.0, 1.0), (1.0, 0.0, 0.0)), ((1.0, 5.0, 1.0), (-1.0, 0.0, 0.0))])
            self.assertEqual(hits[0][0], "occupied")
            self.assertAlmostEqual(hits[0][1], 4.0, places=4)
            self.assertEqual(hits[0][2][0], 50)
            self.assertEqual(hits[1][0], "no_hit")
            snap = c.export_map(snapshot=True).snapshot
            self.assertEqual(c.cast_rays([((1.0, 5.0, 1.0), (1.0, 0.0, 0.0))], snapshot=snap)[0], hits[0])
            order, cost, optimal = c.solve_tsp(euclidean_costs([(0, 0), (3, 0), (3, 4), (0, 4), (1.5, 2)]))
            self.assertTrue(optimal)
            self.assertAlmostEqual(cost, 15.0)
            self.assertEqual(sorted(order), [0, 1, 2, 3, 4])
            c.close_session()

    def test_planner_commands_and_tours(self):
        with self.client() as c:
            c.open_session("py-planner", bounds=((0, 0, 0), (10, 10, 3)), method="sedem")
            wall = [(5.05, 3.05 + 0.1 * j, 0.25 + 0.1 * k) for j in range(40) for k in range(20)]
            c.send_points(wall, origin=(1.0, 5.0, 1.0))
            cmd = None
            for k in range(6):
                cmd = c.next_command(float(k), body_state(1.0, 5.0))
                self.assertNotEqual(cmd.kind, pb.RobotCommand.DONE)
                if cmd.tour_version > 0:
                    break
            self.assertGreater(cmd.tour_version, 0)
            watch = c.watch_tour(timeout_s=10)
            first = next(watch)
            self.assertEqual(first.version, cmd.tour_version)
            self.assertGreater(len(first.viewpoints), 0)
            watch.cancel()
            c.close_session()

    def test_bad_input_is_invalid_argument_with_a_reason(self):
        with self.client() as c:
            with self.assertRaises(grpc.RpcError) as e:
                c.solve_tsp([[0, float("nan")], [1, 0]])
            self.assertEqual(e.exception.code(), grpc.StatusCode.INVALID_ARGUMENT)
            self.assertIn("cost(0, 1) = nan", e.exception.details())
            with self.assertRaises(grpc.RpcError) as e:
                c.queries.CastRays(pb.CastRaysRequest(rays=b"\0" * 30, map=pb.MapSource(session_id="x")),
                                   metadata=c.metadata, timeout=30)
            self.assertEqual(e.exception.code(), grpc.StatusCode.INVALID_ARGUMENT)
            self.assertIn("not a multiple of 24", e.exception.details())
            # and the server goes on serving
            self.assertTrue(c.solve_tsp([[0, 1], [1, 0]])[2])

    def test_token_is_required(self):
        with self.client(token=None) as c:
            with self.assertRaises(grpc.RpcError) as e:
                c.solve_tsp([[0, 1], [1, 0]])
            self.assertEqual(e.exception.code(), grpc.StatusCode.UNAUTHENTICATED)
        with self.client(token="wrong") as c:
            with self.assertRaises(grpc.RpcError) as e:
                c.solve_tsp([[0, 1], [1, 0]])
            self.assertEqual(e.exception.code(), grpc.StatusCode.UNAUTHENTICATED)

    def test_example_runs(self):
        out = subprocess.run([sys.executable, os.path.join(HERE, "..", "example.py"), "--server", self.server.target,
                              "--token", "py-token"], capture_output=True, text=True, timeout=60)
        self.assertEqual(out.returncode, 0, out.stderr)
        self.assertIn("occupied at  4.00 m", out.stdout)
        self.assertIn("cost 15.000 (optimal)", out.stdout)


if __name__ == "__main__":
    unittest.main(verbosity=2)
