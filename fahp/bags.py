"""Runs as ROS 2 bags, and recorded scans replayed (docs/robot.md), through the rosbags library.

:func:`record` runs a planner in the simulator and keeps what each cycle sensed and commanded;
:func:`write_bag` writes it as a rosbag2 directory (MCAP or sqlite3 storage) that Foxglove Studio and rviz2
open: ``/scan`` (what the planner was given, noisy under noise), ``/odom`` (what it believed), ``/tf`` and
``/tf_static`` (``map -> odom -> base_link -> laser``), ``/ground_truth`` (the simulator's pose),
``/subgoal``, ``/plan`` (a route planner's route), ``/goal_pose`` and ``/map`` (the world as an occupancy
grid). :func:`replay` reads ``/scan`` and ``/odom`` (and ``/goal_pose``) of any ROS 2 or ROS 1 bag and
runs :class:`fahp.planners.navigator.Navigator` over the recorded scans: the decisions it would have made.
rosbags (Apache-2.0, pure Python, no ROS needed) is imported only here.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import NamedTuple

import numpy as np

from .planners.navigator import Navigator, Scan, pose_from_msg, quaternion_from_yaw, stamp_seconds, yaw_from_quaternion
from .sim.loop import Move, duration, run

__all__ = ["STORAGES", "TOPICS", "FRAMES", "EPOCH", "MAX_MESSAGES", "Cycle", "record", "write_bag", "read_bag",
           "Replay", "replay", "BagError", "frame_of"]

#: The rosbag2 storage plugins a bag can be written with.
STORAGES = ("mcap", "sqlite3")

#: The topics :func:`write_bag` writes and their message types.
TOPICS = {"/map": "nav_msgs/msg/OccupancyGrid", "/goal_pose": "geometry_msgs/msg/PoseStamped",
          "/tf_static": "tf2_msgs/msg/TFMessage", "/tf": "tf2_msgs/msg/TFMessage",
          "/scan": "sensor_msgs/msg/LaserScan", "/odom": "nav_msgs/msg/Odometry",
          "/ground_truth": "geometry_msgs/msg/PoseStamped", "/subgoal": "geometry_msgs/msg/PoseStamped",
          "/plan": "nav_msgs/msg/Path"}

#: The frames of a bag (REP 105): the world, the odometry frame, the body, the laser.
FRAMES = ("map", "odom", "base_link", "laser")

#: [s] the time of a run's first cycle in its bag (ROS reads a zero stamp as "unset").
EPOCH = 1.0

#: Most messages :func:`replay` reads from a bag (about an hour of a 10 Hz scanner with 100 Hz odometry):
#: a larger bag is refused rather than read without bound.
MAX_MESSAGES = 500_000

#: [m] the occupancy grid's cell, coarser for a world that would need more than 4 M cells.
MAP_RESOLUTION = 0.05


class BagError(ValueError):
    """A bag that cannot be replayed: a topic, type or stamp missing or malformed."""


class Cycle(NamedTuple):
    """One cycle of a recorded run.

    Attributes
    ----------
    t : float
        [s] when the cycle's scan was taken (from :data:`EPOCH`, the moves timed at the robot's limits).
    truth : ndarray (3,)
        The simulator's pose [m, m, rad].
    estimate : ndarray (3,)
        The pose the planner was told (its localised estimate).
    odom : ndarray (3,) or None
        Its odometry-frame pose, for a planner with a map under the odometry estimator.
    ranges : ndarray (beams,) or None
        The scan it was given [m].
    action : Move or Stop
        What it answered.
    evaluation : Evaluation or None
        A sub-goal planner's decision of the cycle.
    route : ndarray (k, 2) or None
        A route planner's route after the cycle [m].
    """

    t: float
    truth: np.ndarray
    estimate: np.ndarray
    odom: np.ndarray | None
    ranges: np.ndarray | None
    action: object
    evaluation: object
    route: np.ndarray | None


class _Observed:
    """A planner whose runs keep every cycle's percept and answer: every attribute the planner's."""

    def __init__(self, planner, cycles: list):
        self._planner, self._cycles = planner, cycles

    def __getattr__(self, name):
        return getattr(self._planner, name)

    def start(self, task):
        return _ObservedMind(self._planner.start(task), self._cycles)


class _ObservedMind:
    def __init__(self, mind, cycles: list):
        self.mind, self.cycles = mind, cycles

    def decide(self, percept):
        action = self.mind.decide(percept)
        follower = getattr(self.mind, "follower", None)
        route = None if follower is None or follower.route is None else follower.route.points.copy()
        self.cycles.append((percept, action, getattr(self.mind, "last", None), route))
        return action


def record(world, planner, *, noise=None, noise_seed: int = 0, max_steps: int | None = None):
    """Run ``planner`` in ``world`` (:func:`fahp.sim.loop.run`, the same run) and keep every cycle.

    Returns
    -------
    result : NavigationResult
    cycles : list of Cycle
    """
    kept: list = []
    result = run(world, _Observed(planner, kept), noise=noise, noise_seed=noise_seed, max_steps=max_steps)
    cycles, i, t = [], 0, EPOCH
    for percept, action, evaluation, route in kept:
        truth = result.path[min(i, len(result.path) - 1)]
        cycles.append(Cycle(t, truth.copy(), np.array(percept.pose, dtype=float),
                            None if percept.odom is None else np.array(percept.odom, dtype=float),
                            percept.ranges, action, evaluation, route))
        if isinstance(action, Move):
            executed = result.path[i + 1:i + 1 + len(action.poses)]
            if len(executed):
                t += duration(planner, world.robot, truth, action._replace(poses=executed))
            i += len(action.poses)
    return result, cycles


def _typestore():
    from rosbags.typesys import Stores, get_typestore

    return get_typestore(Stores.ROS2_HUMBLE)


class _Messages:
    """The message constructors of a typestore, by short name."""

    def __init__(self, store):
        self.store = store
        t = store.types
        self.Time, self.Header = t["builtin_interfaces/msg/Time"], t["std_msgs/msg/Header"]
        self.Point, self.Quat = t["geometry_msgs/msg/Point"], t["geometry_msgs/msg/Quaternion"]
        self.Pose, self.PoseStamped = t["geometry_msgs/msg/Pose"], t["geometry_msgs/msg/PoseStamped"]
        self.Vec, self.Transform = t["geometry_msgs/msg/Vector3"], t["geometry_msgs/msg/Transform"]
        self.TransformStamped, self.TF = t["geometry_msgs/msg/TransformStamped"], t["tf2_msgs/msg/TFMessage"]
        self.Twist, self.TwistCov = t["geometry_msgs/msg/Twist"], t["geometry_msgs/msg/TwistWithCovariance"]
        self.PoseCov, self.Odometry = t["geometry_msgs/msg/PoseWithCovariance"], t["nav_msgs/msg/Odometry"]
        self.LaserScan, self.Path = t["sensor_msgs/msg/LaserScan"], t["nav_msgs/msg/Path"]
        self.Grid, self.MapMeta = t["nav_msgs/msg/OccupancyGrid"], t["nav_msgs/msg/MapMetaData"]

    def header(self, t: float, frame: str):
        ns = int(round(t * 1e9))
        return self.Header(stamp=self.Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000), frame_id=frame)

    def pose(self, p):
        return self.Pose(position=self.Point(x=float(p[0]), y=float(p[1]), z=0.0),
                         orientation=self.Quat(*quaternion_from_yaw(float(p[2]))))

    def stamped(self, t: float, frame: str, p):
        return self.PoseStamped(header=self.header(t, frame), pose=self.pose(p))

    def transform(self, t: float, parent: str, child: str, p):
        x, y, z, w = quaternion_from_yaw(float(p[2]))
        return self.TransformStamped(header=self.header(t, parent), child_frame_id=child, transform=self.Transform(
            translation=self.Vec(x=float(p[0]), y=float(p[1]), z=0.0), rotation=self.Quat(x=x, y=y, z=z, w=w)))


def _compose(a, b) -> np.ndarray:
    """The pose ``a * b`` (b given in a's frame)."""
    c, s = math.cos(a[2]), math.sin(a[2])
    return np.array([a[0] + c * b[0] - s * b[1], a[1] + s * b[0] + c * b[1], a[2] + b[2]])


def _inverse(a) -> np.ndarray:
    c, s = math.cos(a[2]), math.sin(a[2])
    return np.array([-(c * a[0] + s * a[1]), s * a[0] - c * a[1], -a[2]])


def _grid(m: _Messages, world, t: float):
    from .sim.raster import occupancy_grid

    x0, y0, x1, y1 = world.bounds
    res = max(MAP_RESOLUTION, math.sqrt((x1 - x0) * (y1 - y0) / 4e6))
    occ, xs, ys = occupancy_grid(world, res)
    meta = m.MapMeta(map_load_time=m.header(t, "map").stamp, resolution=float(res), width=len(xs), height=len(ys),
                     origin=m.pose((xs[0] - res / 2, ys[0] - res / 2, 0.0)))
    return m.Grid(header=m.header(t, "map"), info=meta, data=np.where(occ, 100, 0).astype(np.int8).ravel())


def write_bag(path, world, result, cycles, *, storage: str = "mcap") -> Path:
    """Write a recorded run (:func:`record`) as a rosbag2 directory at ``path``.

    ``/odom`` is what the robot believed: its odometry-frame pose if the planner keeps one, else its pose
    estimate (then ``map -> odom`` is the identity); ``/tf`` carries ``map -> odom`` (the localiser's
    correction) and ``odom -> base_link``; the truth is on ``/ground_truth``. A beam without an echo is
    written ``+inf`` (REP 117). Stamps are the cycles' times (:attr:`Cycle.t`).

    Raises
    ------
    ValueError
        If ``storage`` is not one of :data:`STORAGES`, ``path`` exists, or the run has no scans.
    """
    from rosbags.rosbag2 import Writer
    from rosbags.rosbag2.enums import StoragePlugin

    if storage not in STORAGES:
        raise ValueError(f"storage must be one of {STORAGES}, got {storage!r}")
    path = Path(path)
    if path.exists():
        raise ValueError(f"bag {path} exists; rosbag2 writes a new directory")
    if not path.parent.is_dir():
        raise ValueError(f"bag {path}: the folder {path.parent} does not exist")
    if not any(c.ranges is not None for c in cycles):
        raise ValueError("the run has no scans to write (a planner that does not sense)")
    store, lrf = _typestore(), world.robot.sensor
    m = _Messages(store)
    plugin = StoragePlugin.MCAP if storage == "mcap" else StoragePlugin.SQLITE3
    with Writer(path, version=9, storage_plugin=plugin) as writer:
        conn = {topic: writer.add_connection(topic, kind, typestore=store) for topic, kind in TOPICS.items()}

        def put(topic, t, msg):
            writer.write(conn[topic], int(round(t * 1e9)), store.serialize_cdr(msg, TOPICS[topic]))

        t0 = cycles[0].t if cycles else EPOCH
        put("/map", t0, _grid(m, world, t0))
        put("/goal_pose", t0, m.stamped(t0, "map", (world.goal[0], world.goal[1], 0.0)))
        put("/tf_static", t0, m.TF(transforms=[m.transform(t0, "base_link", "laser", (0.0, 0.0, 0.0))]))
        zero = np.zeros(36)
        route = None
        for c in cycles:
            believed = c.estimate if c.odom is None else c.odom
            map_odom = np.zeros(3) if c.odom is None else _compose(c.estimate, _inverse(c.odom))
            put("/tf", c.t, m.TF(transforms=[m.transform(c.t, "map", "odom", map_odom),
                                             m.transform(c.t, "odom", "base_link", believed)]))
            put("/odom", c.t, m.Odometry(header=m.header(c.t, "odom"), child_frame_id="base_link",
                                         pose=m.PoseCov(pose=m.pose(believed), covariance=zero),
                                         twist=m.TwistCov(twist=m.Twist(linear=m.Vec(0.0, 0.0, 0.0),
                                                                        angular=m.Vec(0.0, 0.0, 0.0)),
                                                          covariance=zero)))
            put("/ground_truth", c.t, m.stamped(c.t, "map", c.truth))
            if c.ranges is not None:
                r = np.where(np.asarray(c.ranges) >= lrf.range, np.inf, c.ranges).astype(np.float32)
                put("/scan", c.t, m.LaserScan(
                    header=m.header(c.t, "laser"), angle_min=float(lrf.relative_angles[0]),
                    angle_max=float(lrf.relative_angles[-1]), angle_increment=float(lrf.resolution),
                    time_increment=0.0, scan_time=0.0, range_min=0.0, range_max=float(lrf.range), ranges=r,
                    intensities=np.zeros(0, dtype=np.float32)))
            if c.evaluation is not None and c.evaluation.choice is not None:
                put("/subgoal", c.t, m.stamped(c.t, "odom", c.evaluation.subgoal))
            if c.route is not None and (route is None or not np.array_equal(route, c.route)):
                route = c.route
                put("/plan", c.t, m.Path(header=m.header(c.t, "map"),
                                         poses=[m.stamped(c.t, "map", (x, y, 0.0)) for x, y in route]))
    return path


def frame_of(msg) -> str:
    """The frame a message is stamped in: its header's, or for a ``tf2_msgs/TFMessage`` its transforms'
    ``parent -> child`` pairs."""
    if hasattr(msg, "transforms"):
        return ", ".join(f"{t.header.frame_id} -> {t.child_frame_id}" for t in msg.transforms)
    return msg.header.frame_id


def _reader(path):
    from rosbags.highlevel import AnyReader

    path = Path(path)
    if not path.exists():
        raise BagError(f"bag {path} does not exist")
    try:
        return AnyReader([path], default_typestore=_typestore())
    except Exception as e:  # rosbags raises its own errors for what is not a bag
        raise BagError(f"bag {path}: not a readable ROS bag ({type(e).__name__}: {e})") from None


def read_bag(path, topics=None, limit: int = MAX_MESSAGES) -> dict:
    """Every message of ``topics`` (default all) as ``{topic: [(bag time [ns], message), ...]}``.

    Raises
    ------
    BagError
        If the path is not a readable bag, a message cannot be decoded or there are more than ``limit``.
    """
    out: dict = {}
    with _reader(path) as reader:
        conns = [c for c in reader.connections if topics is None or c.topic in topics]
        for n, (conn, t, raw) in enumerate(reader.messages(connections=conns)):
            if n >= limit:
                raise BagError(f"bag {path}: more than {limit:,} messages")
            out.setdefault(conn.topic, []).append((t, _decode(reader, raw, conn, n)))
    return out


def _decode(reader, raw, conn, n: int):
    try:
        return reader.deserialize(raw, conn.msgtype)
    except Exception as e:
        raise BagError(f"bag: message {n} on {conn.topic} cannot be decoded as {conn.msgtype} "
                       f"({type(e).__name__})") from None


class Replay(NamedTuple):
    """The decisions a planner would have made on a bag's scans.

    Attributes
    ----------
    rows : pandas.DataFrame
        One row per scan: its stamp [s], the pose [m, m, rad], the command (kind, target pose, status),
        the chosen beam, the candidates' reach [m] and the number of alternatives.
    evaluations : list
        The :class:`fahp.planners.cycle.Evaluation` of each scan (None where none was made).
    scans : list of Scan
        The scans as read.
    poses : ndarray (n, 3)
        The pose each scan was decided from.
    goal : ndarray (2,)
    navigator : Navigator
    """

    rows: object
    evaluations: list
    scans: list
    poses: np.ndarray
    goal: np.ndarray
    navigator: Navigator


def _stamp(msg, topic: str, n: int) -> float:
    header = getattr(msg, "header", None)
    stamp = getattr(header, "stamp", None)
    if stamp is None or not hasattr(stamp, "sec") or not hasattr(stamp, "nanosec"):
        raise BagError(f"bag: message {n} on {topic} has no header stamp")
    if not 0 <= int(stamp.nanosec) < 1_000_000_000 or int(stamp.sec) < 0:
        raise BagError(f"bag: message {n} on {topic} has a malformed stamp ({stamp.sec} s, {stamp.nanosec} ns)")
    return stamp_seconds(stamp)


def replay(path, planner="fahp_safe", *, goal=None, radius: float = 0.3, mount=None,
           scan_topic: str = "/scan", odom_topic: str = "/odom", limit: int = MAX_MESSAGES) -> Replay:
    """Run :class:`fahp.planners.navigator.Navigator` over the scans of the bag at ``path``.

    Each ``scan_topic`` LaserScan is decided from the latest ``odom_topic`` Odometry stamped at or before
    it (header stamps); the goal is ``goal`` [m], else the last ``/goal_pose`` of the bag, read in the
    odometry frame. The laser's mount is ``mount`` (x, y, yaw), else ``/tf_static``'s ``base_link`` to the
    scan's frame, else the centre. The scanner is the bag's.

    Raises
    ------
    BagError
        If the bag is not readable, a topic is missing or has another type, a stamp is missing or
        malformed, the scans' stamps go back in time, no odometry precedes the first scan, there is no
        goal, or the bag holds more than ``limit`` messages. Nothing is written.
    ValueError
        From the navigator: a scan whose geometry differs from the first.
    """
    import pandas as pd

    wanted = {scan_topic: "sensor_msgs/msg/LaserScan", odom_topic: "nav_msgs/msg/Odometry"}
    optional = {"/goal_pose": "geometry_msgs/msg/PoseStamped", "/tf_static": "tf2_msgs/msg/TFMessage"}
    with _reader(path) as reader:
        types = {}
        for c in reader.connections:
            types.setdefault(c.topic, c.msgtype)
        for topic, kind in wanted.items():
            if topic not in types:
                raise BagError(f"bag {path}: no {topic} topic (it has {sorted(types) or 'none'})")
        for topic, kind in {**wanted, **optional}.items():
            if topic in types and types[topic] != kind:
                raise BagError(f"bag {path}: {topic} is {types[topic]}, not {kind}")
        if reader.message_count > limit:
            raise BagError(f"bag {path}: {reader.message_count:,} messages, more than {limit:,}")
        conns = [c for c in reader.connections if c.topic in {**wanted, **optional}]
        odom_t, odom_p, goals, statics, scans = [], [], [], [], []
        for n, (conn, _, raw) in enumerate(reader.messages(connections=conns)):
            msg = _decode(reader, raw, conn, n)
            if conn.topic == odom_topic:
                odom_t.append(_stamp(msg, conn.topic, n))
                odom_p.append(_pose(msg, conn.topic, n))
            elif conn.topic == scan_topic:
                scans.append((_stamp(msg, conn.topic, n), msg))
            elif conn.topic == "/goal_pose":
                goals.append(_pose(msg, conn.topic, n))
            else:
                statics.extend(msg.transforms)
    if not scans:
        raise BagError(f"bag {path}: {scan_topic} holds no message")
    stamps = np.array([t for t, _ in scans])
    if np.any(np.diff(stamps) < 0):
        k = int(np.flatnonzero(np.diff(stamps) < 0)[0]) + 1
        raise BagError(f"bag {path}: {scan_topic} stamps go back in time at message {k}")
    order = np.argsort(np.array(odom_t), kind="stable")
    odom_t, odom_p = np.array(odom_t)[order], np.array(odom_p).reshape(-1, 3)[order]
    if len(odom_t) == 0 or odom_t[0] > stamps[0]:
        raise BagError(f"bag {path}: no {odom_topic} message at or before the first scan ({stamps[0]:.9f} s)")
    if goal is None:
        if not goals:
            raise BagError(f"bag {path}: no /goal_pose; give the goal")
        goal = goals[-1][:2]
    goal = np.asarray(goal, dtype=float)
    if mount is None:
        mount = _mount(statics, scans[0][1])
    nav = Navigator(planner, radius=radius, mount=mount)
    rows, evaluations, poses, read = [], [], [], []
    for k, (t, msg) in enumerate(scans):
        pose = odom_p[np.searchsorted(odom_t, t, side="right") - 1]
        try:
            scan = Scan.from_msg(msg)
        except (TypeError, ValueError) as e:
            raise BagError(f"bag {path}: {scan_topic} message {k}: {e}") from None
        cmd = nav.decide(scan, pose, goal)
        ev = cmd.evaluation
        evaluations.append(ev)
        poses.append(pose)
        read.append(scan)
        target = (np.nan,) * 3 if cmd.pose is None else tuple(float(v) for v in cmd.pose)
        rows.append({"scan": k, "stamp_s": t, "x_m": pose[0], "y_m": pose[1], "yaw_rad": pose[2],
                     "command": cmd.kind, "target_x_m": target[0], "target_y_m": target[1],
                     "target_yaw_rad": target[2], "status": cmd.status or "",
                     "beam": -1 if ev is None or ev.choice is None else ev.choice,
                     "reach_m": np.nan if ev is None else ev.reach,
                     "alternatives": 0 if ev is None else len(ev.alternatives)})
        if cmd.status is not None and cmd.kind == "stop":
            break
    return Replay(pd.DataFrame(rows), evaluations, read, np.array(poses), goal, nav)


def _pose(msg, topic: str, n: int) -> np.ndarray:
    try:
        return pose_from_msg(msg)
    except (TypeError, ValueError) as e:
        raise BagError(f"bag: message {n} on {topic}: {e}") from None


def _mount(transforms, scan_msg) -> tuple[float, float, float]:
    """The laser's pose in ``base_link`` from ``/tf_static`` (x, y, yaw), or the centre."""
    frame = getattr(getattr(scan_msg, "header", None), "frame_id", "")
    for tf in transforms:
        if tf.header.frame_id == "base_link" and tf.child_frame_id == frame:
            q, v = tf.transform.rotation, tf.transform.translation
            return float(v.x), float(v.y), yaw_from_quaternion(q.x, q.y, q.z, q.w)
    return 0.0, 0.0, 0.0
