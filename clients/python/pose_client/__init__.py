"""Thin Python client of the POSE planning service (pose.v1 over gRPC).

The stubs (pose.v1.pose_pb2, pose_pb2_grpc) are generated at build time into <build>/python,
next to a copy of this package: put that folder on PYTHONPATH. Uses Debian's python3-grpcio
and python3-protobuf (run with /usr/bin/python3).

    from pose_client import Client
    with Client("127.0.0.1:50051") as c:
        session = c.open_session("bot", bounds=((0, 0, 0), (10, 10, 3)), method="sedem")
        c.send_points([(5.0, y * 0.1, 1.0) for y in range(50)], origin=(1.0, 2.5, 1.0))
        hits = c.cast_rays([((1.0, 2.5, 1.0), (1.0, 0.0, 0.0))])
        order, cost, optimal = c.solve_tsp([[0, 1], [1, 0]])
"""
import math
import struct

import grpc

from pose.v1 import pose_pb2 as pb
from pose.v1 import pose_pb2_grpc as rpc

__all__ = ["Client", "pb", "rpc", "pack_points", "pack_rays", "body_state", "euclidean_costs"]

OUTCOMES = {pb.CastRaysResponse.NO_HIT: "no_hit", pb.CastRaysResponse.OCCUPIED: "occupied",
            pb.CastRaysResponse.UNKNOWN: "unknown"}


def pack_points(points, origin):
    """A PointCloud of FLOAT32 x, y, z records (world frame) seen from `origin`."""
    cloud = pb.PointCloud(point_step=12, point_count=len(points))
    for k, name in enumerate("xyz"):
        cloud.fields.add(name=name, offset=4 * k, type=pb.PointField.FLOAT32, count=1)
    cloud.data = b"".join(struct.pack("<3f", *p) for p in points)
    cloud.sensor_pose.position.x, cloud.sensor_pose.position.y, cloud.sensor_pose.position.z = origin
    cloud.sensor_pose.orientation.w = 1.0
    return cloud


def pack_rays(rays):
    """CastRaysRequest.rays: 24-byte little-endian float32 records (ox, oy, oz, dx, dy, dz)."""
    return b"".join(struct.pack("<6f", *o, *d) for o, d in rays)


class Client:
    def __init__(self, target, token=None, root_cert=None, timeout_s=60.0, max_message_bytes=64 << 20):
        options = [("grpc.max_receive_message_length", max_message_bytes),
                   ("grpc.max_send_message_length", max_message_bytes)]
        if root_cert:
            with open(root_cert, "rb") as f:
                creds = grpc.ssl_channel_credentials(root_certificates=f.read())
            self.channel = grpc.secure_channel(target, creds, options=options)
        else:
            self.channel = grpc.insecure_channel(target, options=options)
        self.metadata = [("authorization", "Bearer " + token)] if token else []
        self.timeout_s = timeout_s
        self.sessions = rpc.SessionsStub(self.channel)
        self.sensors = rpc.SensorsStub(self.channel)
        self.planner = rpc.PlannerStub(self.channel)
        self.queries = rpc.QueriesStub(self.channel)
        self.session_id = None
        self.frames_sent = 0

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.channel.close()

    def _call(self, method, request):
        return method(request, timeout=self.timeout_s, metadata=self.metadata)

    def open_session(self, robot_name, bounds, method="pose", target_classes=(), class_names=(), profile="sim",
                     seed=1, resume=False, occupancy_only=True):
        (x0, y0, z0), (x1, y1, z1) = bounds
        req = pb.OpenSessionRequest(robot_name=robot_name, method=method, profile=profile, seed=seed,
                                    resume=resume, occupancy_only=occupancy_only,
                                    target_classes=list(target_classes), class_names=list(class_names))
        req.exploration_bounds.min.x, req.exploration_bounds.min.y, req.exploration_bounds.min.z = x0, y0, z0
        req.exploration_bounds.max.x, req.exploration_bounds.max.y, req.exploration_bounds.max.z = x1, y1, z1
        session = self._call(self.sessions.OpenSession, req)
        self.session_id = session.session_id
        self.frames_sent = session.frames
        return session

    def close_session(self, save_snapshot=False):
        self._call(self.sessions.CloseSession,
                   pb.CloseSessionRequest(session_id=self.session_id, save_snapshot=save_snapshot))

    def send_frames(self, frames):
        """Streams SensorFrame messages (one client-streaming call); returns the StreamSummary."""
        frames = list(frames)
        for f in frames:
            f.session_id = f.session_id or self.session_id
        summary = self.sensors.StreamFrames(iter(frames), timeout=self.timeout_s, metadata=self.metadata)
        self.frames_sent += summary.frames_accepted + summary.frames_rejected
        return summary

    def send_points(self, points, origin, mission_time_s=0.0):
        frame = pb.SensorFrame(mission_time_s=mission_time_s)
        frame.cloud.CopyFrom(pack_points(points, origin))
        return self.send_frames([frame])

    def cast_rays(self, rays, max_range_m=8.0, stop_at_unknown=False, session_id=None, snapshot=None):
        """[(outcome, distance_m, (kx, ky, kz))] per ray, on the session's map or a snapshot."""
        req = pb.CastRaysRequest(rays=pack_rays(rays), max_range_m=max_range_m, stop_at_unknown=stop_at_unknown)
        if snapshot is not None:
            req.map.snapshot = snapshot
        else:
            req.map.session_id = session_id or self.session_id
        res = self._call(self.queries.CastRays, req)
        keys = [struct.unpack_from("<3i", res.keys, 12 * i) for i in range(len(res.outcomes))]
        return [(OUTCOMES[o], d, k) for o, d, k in zip(res.outcomes, res.distances_m, keys)]

    def solve_tsp(self, costs, ends="closed", start=0, end=0, max_iterations=0, time_limit_ms=0.0, seed=1):
        """(order, cost, proven_optimal) for a square cost matrix (list of rows)."""
        n = len(costs)
        flat = [float(c) for row in costs for c in row]
        kind = {"closed": pb.SolveTspRequest.CLOSED, "open_from": pb.SolveTspRequest.OPEN_FROM,
                "open_between": pb.SolveTspRequest.OPEN_BETWEEN}[ends]
        res = self._call(self.queries.SolveTsp, pb.SolveTspRequest(
            n=n, costs=flat, ends=kind, start=start, end=end, max_iterations=max_iterations,
            time_limit_ms=time_limit_ms, seed=seed))
        return list(res.order), res.cost, res.proven_optimal

    def export_map(self, snapshot=False, ply=False, objects=False):
        return self._call(self.planner.ExportMap, pb.ExportMapRequest(
            session_id=self.session_id, include_snapshot=snapshot, include_ply=ply, include_objects=objects))

    def tour(self):
        return self._call(self.planner.GetTour, pb.GetTourRequest(session_id=self.session_id))

    def next_command(self, mission_time_s, state, blocked=False):
        """The planner's next RobotCommand for a robot in `state` (a pb.BodyState, see
        body_state()); the server first maps every frame this client sent."""
        return self._call(self.planner.NextCommand, pb.NextCommandRequest(
            session_id=self.session_id, mission_time_s=mission_time_s, state=state,
            frames_sent=self.frames_sent, blocked=blocked))

    def watch_tour(self, timeout_s=None):
        """Iterates over Tour messages: the current one, then each new plan (stop by breaking
        out, or cancel() the returned call)."""
        return self.planner.WatchTour(pb.WatchTourRequest(session_id=self.session_id), timeout=timeout_s,
                                      metadata=self.metadata)


def body_state(x, y, yaw=0.0, pitch=0.0, roll=0.0):
    return pb.BodyState(x=x, y=y, yaw=yaw, pitch=pitch, roll=roll)


def euclidean_costs(points):
    return [[math.dist(a, b) for b in points] for a in points]

