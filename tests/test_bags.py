"""Runs as ROS 2 bags (rosbags), read back, and replayed through the navigator."""

import math

import numpy as np
import pytest

pytest.importorskip("rosbags")

from fahp import bags, cli  # noqa: E402
from fahp.experiments.factory import load_factory  # noqa: E402
from fahp.planners import registry  # noqa: E402
from fahp.planners.navigator import Navigator, Scan, pose_from_msg, stamp_seconds  # noqa: E402


@pytest.fixture(scope="module")
def world():
    return load_factory()


@pytest.fixture(scope="module")
def runs(world, tmp_path_factory):
    """FAHP_safe on the factory without noise and at typical noise, each recorded and written as a bag."""
    out = {}
    for level in ("none", "typical"):
        result, cycles = bags.record(world, registry.build("fahp_safe"), noise=level, noise_seed=2)
        path = tmp_path_factory.mktemp(level) / "run"
        bags.write_bag(path, world, result, cycles)
        out[level] = (result, cycles, path)
    return out


def test_every_topic_is_written_with_its_type_frame_and_stamps(runs, world):
    result, cycles, path = runs["typical"]
    msgs = bags.read_bag(path)
    assert set(msgs) == set(bags.TOPICS) - {"/plan"}  # no route: a sub-goal planner
    n = len(cycles)
    assert [len(msgs[t]) for t in ("/scan", "/odom", "/tf", "/ground_truth")] == [n] * 4
    assert len(msgs["/subgoal"]) == sum(c.evaluation is not None for c in cycles)
    for topic, frame in (("/scan", "laser"), ("/odom", "odom"), ("/ground_truth", "map"), ("/subgoal", "odom"),
                         ("/goal_pose", "map"), ("/map", "map")):
        assert {m.header.frame_id for _, m in msgs[topic]} == {frame}, topic
        for t, m in msgs[topic]:
            assert t == m.header.stamp.sec * 1_000_000_000 + m.header.stamp.nanosec  # bag time = header stamp
    stamps = [stamp_seconds(m.header.stamp) for _, m in msgs["/scan"]]
    assert stamps[0] == bags.EPOCH and np.all(np.diff(stamps) > 0)
    np.testing.assert_allclose(stamps, [c.t for c in cycles], atol=1e-9)
    # /odom carries the estimate the planner decided from, /ground_truth the simulator's pose.
    for (_, o), (_, g), c in zip(msgs["/odom"], msgs["/ground_truth"], cycles):
        np.testing.assert_allclose(pose_from_msg(o), c.estimate, atol=1e-12)
        np.testing.assert_allclose(pose_from_msg(g)[:2], c.truth[:2], atol=1e-12)
        assert o.child_frame_id == "base_link"
    assert any(not np.allclose(c.estimate, c.truth) for c in cycles)  # under noise they differ
    (_, tf), = msgs["/tf_static"]
    assert [(x.header.frame_id, x.child_frame_id) for x in tf.transforms] == [("base_link", "laser")]
    assert {(x.header.frame_id, x.child_frame_id) for _, m in msgs["/tf"] for x in m.transforms} == {
        ("map", "odom"), ("odom", "base_link")}
    # /scan: float32 readings, +inf where no echo (REP 117), the LRF's geometry.
    lrf = world.robot.sensor
    _, s = msgs["/scan"][0]
    assert s.ranges.dtype == np.float32 and s.ranges.size == lrf.beams and np.isinf(s.ranges).any()
    assert s.angle_min == pytest.approx(-math.pi / 2) and s.angle_increment == pytest.approx(lrf.resolution)
    np.testing.assert_array_equal(np.isinf(s.ranges), cycles[0].ranges >= lrf.range)
    # /map: the world's occupancy at 5 cm, walls occupied.
    (_, grid), = msgs["/map"]
    assert grid.info.resolution == pytest.approx(0.05) and grid.info.width * grid.info.height == grid.data.size
    assert grid.info.width == round(30 / 0.05) and set(np.unique(grid.data)) == {0, 100}
    goal = msgs["/goal_pose"][0][1].pose.position
    assert (goal.x, goal.y) == tuple(world.goal)


def test_replay_equals_the_navigator_on_the_decoded_messages_and_the_run(runs):
    for level, (result, cycles, path) in runs.items():
        rp = bags.replay(path, "fahp_safe")
        # the run's sub-goal beams at every decision
        ran = [-1 if c.evaluation is None or c.evaluation.choice is None else c.evaluation.choice for c in cycles]
        assert rp.rows.beam.tolist() == ran, level
        # the decision API fed the decoded messages, bit for bit
        msgs = bags.read_bag(path, topics=("/scan", "/odom", "/goal_pose"))
        nav = Navigator("fahp_safe")
        goal = pose_from_msg(msgs["/goal_pose"][0][1])[:2]
        for (_, s), (_, o), ev in zip(msgs["/scan"], msgs["/odom"], rp.evaluations):
            mine = nav.decide(Scan.from_msg(s), pose_from_msg(o), goal).evaluation
            assert (mine is None) == (ev is None)
            if ev is not None:
                assert np.array_equal(mine.scores, ev.scores) and mine.choice == ev.choice


def test_a_route_planner_writes_its_route_and_sqlite3_storage_reads_back(world, tmp_path):
    result, cycles = bags.record(world, registry.build("fahp+route"), max_steps=30)
    path = bags.write_bag(tmp_path / "route", world, result, cycles, storage="sqlite3")
    assert any(p.suffix == ".db3" for p in path.iterdir())
    msgs = bags.read_bag(path)
    (_, plan), *_ = msgs["/plan"]
    xy = np.array([[p.pose.position.x, p.pose.position.y] for p in plan.poses])
    np.testing.assert_allclose(xy[0], world.start[:2], atol=0.5)
    np.testing.assert_allclose(xy[-1], world.goal, atol=1e-9)


def test_write_refusals(world, tmp_path, runs):
    result, cycles, path = runs["none"]
    with pytest.raises(ValueError, match="exists"):
        bags.write_bag(path, world, result, cycles)
    with pytest.raises(ValueError, match="storage must be one of"):
        bags.write_bag(tmp_path / "x", world, result, cycles, storage="zip")
    with pytest.raises(ValueError, match="does not exist"):
        bags.write_bag(tmp_path / "no" / "x", world, result, cycles)


def _bag(tmp_path, name, messages):
    """A bag of the given ``(topic, type, time [s], message)``s."""
    from rosbags.rosbag2 import Writer
    from rosbags.rosbag2.enums import StoragePlugin

    store = bags._typestore()
    path = tmp_path / name
    with Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as w:
        conns = {}
        for topic, kind, t, msg in messages:
            if topic not in conns:
                conns[topic] = w.add_connection(topic, kind, typestore=store)
            data = msg if isinstance(msg, bytes) else store.serialize_cdr(msg, kind)
            w.write(conns[topic], int(t * 1e9), data)
    return path


def _scan_odom(m, t, scan_t=None, odom_t=None, pose=(0.0, 0.0, 0.0)):
    scan_t = t if scan_t is None else scan_t
    odom_t = t if odom_t is None else odom_t
    scan = m.LaserScan(header=m.header(scan_t, "laser"), angle_min=-math.pi / 2, angle_max=math.pi / 2,
                       angle_increment=math.pi / 180, time_increment=0.0, scan_time=0.0, range_min=0.0,
                       range_max=25.0, ranges=np.full(181, np.inf, dtype=np.float32),
                       intensities=np.zeros(0, dtype=np.float32))
    zero = np.zeros(36)
    odom = m.Odometry(header=m.header(odom_t, "odom"), child_frame_id="base_link",
                      pose=m.PoseCov(pose=m.pose(pose), covariance=zero),
                      twist=m.TwistCov(twist=m.Twist(linear=m.Vec(0.0, 0.0, 0.0), angular=m.Vec(0.0, 0.0, 0.0)),
                                       covariance=zero))
    return [("/odom", bags.TOPICS["/odom"], t, odom), ("/scan", bags.TOPICS["/scan"], t, scan)]  # bag time t


def test_a_foreign_scanner_bag_is_replayed_with_its_own_sensor(tmp_path):
    """A 181-beam, 25 m scanner mounted 0.1 m ahead of the base, its mount on /tf_static."""
    m = bags._Messages(bags._typestore())
    tf = m.TF(transforms=[m.transform(0.5, "base_link", "laser", (0.1, 0.0, 0.0))])
    msgs = [("/tf_static", bags.TOPICS["/tf_static"], 0.5, tf)]
    for k in range(3):
        msgs += _scan_odom(m, 1.0 + k, pose=(0.0, 0.0, 0.0))
    path = _bag(tmp_path, "foreign", msgs)
    rp = bags.replay(path, "fahp", goal=(10.0, 0.0))
    assert rp.navigator.sensor.beams == 181 and rp.navigator.sensor.range == 25.0
    assert rp.navigator.robot.radius == pytest.approx(0.4)  # 0.3 + the mount's 0.1 m
    assert rp.rows.command.tolist()[0] == "move" and rp.rows.beam.tolist()[0] == 90
    assert rp.rows.target_x_m[0] == pytest.approx(rp.evaluations[0].subgoal[0] - 0.1)


def test_malformed_bags_are_refused_with_one_line_and_nothing_written(tmp_path, capsys):
    m = bags._Messages(bags._typestore())
    good = _scan_odom(m, 1.0) + _scan_odom(m, 2.0)
    goal = [("/goal_pose", bags.TOPICS["/goal_pose"], 1.0, m.stamped(1.0, "odom", (5.0, 0.0, 0.0)))]
    cases = {
        "no odometry topic": ([x for x in good if x[0] == "/scan"] + goal, "no /odom topic"),
        "scan of another type": ([("/scan", bags.TOPICS["/goal_pose"], 1.0, m.stamped(1.0, "laser", (0, 0, 0))),
                                  *[x for x in good if x[0] == "/odom"]] + goal,
                                 "/scan is geometry_msgs/msg/PoseStamped, not sensor_msgs/msg/LaserScan"),
        "scans back in time": (_scan_odom(m, 2.0, odom_t=0.5) + _scan_odom(m, 3.0, scan_t=1.0) + goal,
                               "stamps go back in time"),
        "odometry after the first scan": (_scan_odom(m, 1.0, odom_t=5.0) + goal, "no /odom message at or before"),
        "no goal": (good, "no /goal_pose"),
        "a message that is no LaserScan": ([("/odom", bags.TOPICS["/odom"], 0.5, good[0][3]),
                                            ("/scan", bags.TOPICS["/scan"], 1.0, b"\x00\x01\x00\x00garbage")] + goal,
                                           "cannot be decoded"),
    }
    for name, (messages, match) in cases.items():
        path = _bag(tmp_path, name.replace(" ", "-"), messages)
        with pytest.raises(bags.BagError, match=match):
            bags.replay(path)
        out = tmp_path / f"{name}.csv"
        assert cli.main(["replay", str(path), "--out", str(out)]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and err.startswith("error: bag") and match.split()[0] in err, name
        assert not out.exists()
    assert cli.main(["replay", str(tmp_path / "missing")]) == 2
    (tmp_path / "file.csv").write_text("a,b\n")
    assert cli.main(["replay", str(tmp_path / "file.csv")]) == 2
    assert "not a readable ROS bag" in capsys.readouterr().err
    path = _bag(tmp_path, "ok", good + goal)
    assert cli.main(["replay", str(path), "--planner", "dwa"]) == 2  # argparse: not a sub-goal planner
    with pytest.raises(bags.BagError, match="more than 3"):
        bags.replay(path, limit=3)


def test_cli_navigate_writes_a_bag_that_replay_reads(tmp_path, capsys):
    bag, csv, png = tmp_path / "run", tmp_path / "replay.csv", tmp_path / "replay.png"
    world = str(_factory_json())
    assert cli.main(["navigate", world, "--planner", "fahp_safe", "--noise", "typical", "--bag", str(bag)]) == 0
    assert (bag / "metadata.yaml").exists() and (bag / "run.mcap").exists()
    assert cli.main(["navigate", world, "--bag", str(bag)]) == 2  # exists: refused before the run
    assert cli.main(["replay", str(bag), "--out", str(csv), "--plot", str(png)]) == 0
    out = capsys.readouterr().out
    assert "sub-goal decisions" in out and "501 beams over 180.0 deg" in out
    import pandas as pd

    rows = pd.read_csv(csv)
    assert list(rows.columns[:6]) == ["scan", "stamp_s", "x_m", "y_m", "yaw_rad", "command"]
    assert set(rows.command) <= {"turn", "move", "back", "stop"} and png.stat().st_size > 10_000


def _factory_json():
    from fahp import paths

    return paths.ROOT / "data" / "worlds" / "factory.json"
