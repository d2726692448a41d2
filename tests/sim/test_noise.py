"""Tests of fahp.sim.noise and the loop's noisy runs: levels, parsing, seeded streams, none = no noise."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from fahp import paths
from fahp.experiments.factory import load_factory
from fahp.planners import registry
from fahp.sim.loop import run
from fahp.sim.noise import LEVELS, Channel, Noise, parse_noise

FACTORY = str(paths.WORLDS / "factory.json")


def test_levels_and_parsing():
    assert LEVELS["none"].none and not LEVELS["typical"].none
    assert parse_noise("typical") == LEVELS["typical"]
    t = parse_noise("typical,dropout=0.05")
    assert t.dropout == 0.05 and t.range_sigma == LEVELS["typical"].range_sigma
    assert parse_noise("range_sigma=0.02") == Noise(range_sigma=0.02)
    assert parse_noise(" harsh ") == LEVELS["harsh"]
    assert LEVELS["harsh"].pose_sigma > LEVELS["typical"].pose_sigma > 0


@pytest.mark.parametrize("spec, message", [
    ("bogus", "unknown noise level 'bogus'"), ("", "noise must be one of"), (3, "noise must be one of"),
    ("typical,speed=1", "expected K=V"), ("dropout", "unknown noise level"), ("dropout=x", "must be a number"),
    ("dropout=1", "dropout must be < 1"), ("range_sigma=-1", "range_sigma must be >= 0"),
    ("range_sigma=nan", "must be finite"), ("pose_sigma=5", "at most 1 m"), ("turn_sigma=0.9", "at most 0.5"),
])
def test_bad_noise_is_refused(spec, message):
    with pytest.raises(ValueError, match=message):
        parse_noise(spec)


def test_lrf_noise_keeps_no_echo_and_drops_out():
    ch = Channel(Noise(range_sigma=0.01, dropout=0.1), 4)
    true = np.r_[np.full(400, 1.0), np.full(101, 2.0)]
    noisy = ch.ranges(true, 2.0)
    assert np.all(noisy[400:] == 2.0)  # no echo stays no echo
    echoes = noisy[:400]
    dropped = echoes == 2.0
    assert 20 < dropped.sum() < 70  # about 10 % of 400
    assert abs(np.std(echoes[~dropped] - 1.0) - 0.01) < 0.002 and np.all((noisy >= 0) & (noisy <= 2.0))


def test_pose_error_is_bounded_and_correlated():
    n = Noise(pose_sigma=0.03, heading_sigma=0.02, pose_tau=2.0)
    ch = Channel(n, 1)
    e = np.array([ch.estimate(np.zeros(3), 0.1) for _ in range(4000)])
    assert abs(e[:, 0].std() - 0.03) < 0.01 and abs(e[:, 2].std() - 0.02) < 0.007
    lag = np.corrcoef(e[:-1, 0], e[1:, 0])[0, 1]
    assert lag == pytest.approx(np.exp(-0.1 / 2.0), abs=0.05)  # the Gauss-Markov correlation per step
    white = Channel(Noise(pose_sigma=0.03), 1)
    w = np.array([white.estimate(np.zeros(3), 0.1) for _ in range(2000)])
    assert abs(np.corrcoef(w[:-1, 0], w[1:, 0])[0, 1]) < 0.1


def test_execution_scales_the_commanded_move_from_the_true_pose():
    ch = Channel(Noise(speed_bias=0.1, turn_bias=0.2), 0)
    est, true = np.array([1.0, 1.0, 0.0]), np.array([1.5, 0.5, np.pi / 2])
    poses, sweep = ch.execute(est, true, np.array([[2.0, 1.0, 0.5]]), np.array([[1.0, 1.0], [2.0, 1.0]]))
    gain_d, gain_t = 1 + ch.speed_bias, 1 + ch.turn_bias
    np.testing.assert_allclose(poses[0], [1.5, 0.5 + gain_d, np.pi / 2 + 0.5 * gain_t])
    np.testing.assert_allclose(sweep, [[1.5, 0.5], [1.5, 0.5 + gain_d]])


@pytest.mark.parametrize("name", list(registry.PLANNERS))
def test_noise_none_is_the_noise_free_run_and_a_seed_repeats(name):
    w = load_factory()
    planner = registry.build(name)
    steps = 200 if name in ("dwa", "dwa+route", "unicycle", "apf") else 15
    kw = {"goal": (15.0, 72.0), "max_steps": steps}  # 9 m down the aisle
    plain = run(w, planner, **kw)
    none = run(w, planner, **kw, noise="none", noise_seed=9)
    assert none.status == plain.status and np.array_equal(none.path, plain.path)
    a = run(w, planner, **kw, noise="typical", noise_seed=3)
    b = run(w, planner, **kw, noise="typical", noise_seed=3)
    c = run(w, planner, **kw, noise="typical", noise_seed=4)
    assert a.status == b.status and np.array_equal(a.path, b.path)
    assert not np.array_equal(a.path, plain.path) and not np.array_equal(a.path, c.path)


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "fahp", *args], capture_output=True, text=True, timeout=300,
                          cwd=paths.ROOT)


def test_cli_noise_is_deterministic_and_none_is_the_default(tmp_path):
    outs = []
    for k in range(2):
        out = tmp_path / f"r{k}.json"
        r = _cli("navigate", FACTORY, "--planner", "fahp_safe", "--noise", "typical", "--noise-seed", "3",
                 "--max-steps", "20", "--out", str(out))
        assert r.returncode == 0, r.stderr
        outs.append(json.loads(out.read_text()))
    assert outs[0]["path"] == outs[1]["path"] and outs[0]["noise"] == "typical" and outs[0]["noise_seed"] == 3
    plain, none = tmp_path / "p.json", tmp_path / "n.json"
    assert _cli("navigate", FACTORY, "--max-steps", "20", "--out", str(plain)).returncode == 0
    assert _cli("navigate", FACTORY, "--max-steps", "20", "--noise", "none", "--noise-seed", "5",
                "--out", str(none)).returncode == 0
    assert json.loads(plain.read_text())["path"] == json.loads(none.read_text())["path"]


@pytest.mark.parametrize("args, message", [
    (["--noise", "loud"], "--noise: unknown noise level 'loud'"), (["--noise", "dropout=2"], "dropout must be < 1"),
    (["--noise-seed", "-1"], "--noise-seed must be >= 0"), (["--noise-seed", "x"], "invalid int value"),
])
def test_cli_bad_noise_is_one_line(args, message):
    r = _cli("navigate", FACTORY, *args)
    assert r.returncode == 2 and message in r.stderr and "Traceback" not in r.stderr


class _Declares:
    """A planner that drives straight at the goal in moves of at most 1 m and declares arrival itself
    (``goal_tolerance`` None) when its estimate is within ``said`` of it, or ends the run at once."""

    name, max_steps, senses, dt, goal_tolerance, knows, sm_max = "declares", 50, False, None, None, "scan", 1.0

    def __init__(self, said: float = 0.05, at_once: bool = False):
        self.said, self.at_once = said, at_once

    def start(self, task):
        self.goal = task.goal
        return self

    def decide(self, percept):
        from fahp.sim.loop import Move, Stop

        x, y, _ = percept.pose
        d = float(np.hypot(*(self.goal - (x, y))))
        if self.at_once or d <= self.said:
            return Stop("reached")
        k = min(1.0, 1.0 / d)
        nx, ny = x + k * (self.goal[0] - x), y + k * (self.goal[1] - y)
        return Move(np.array([[nx, ny, np.arctan2(ny - y, nx - x)]]))


def _open(start=(1.0, 5.0, 0.0), goal=(6.0, 5.0)):
    from fahp.sim.shapes import World

    return World("open", (0, 0, 10, 10), (), start, goal)


@pytest.mark.parametrize("start, status, error", [((5.8, 5.0, 0.0), "reached", 0.2), ((5.7, 5.0, 0.0), "missed", 0.3),
                                                  ((1.0, 5.0, 0.0), "missed", 5.0)])
def test_the_judge_checks_a_declared_arrival_against_the_truth(start, status, error):
    """Declared at once, without noise: reached within 0.25 m (Nav2's goal checker), missed beyond."""
    from fahp import model

    assert model.ARRIVAL_TOLERANCE == 0.25
    r = run(_open(start), _Declares(at_once=True))
    assert r.status == status and r.arrival_error == pytest.approx(error)


def test_arrival_is_decided_from_the_estimate_and_judged_on_the_truth():
    """Under a poor localiser the planner's estimate says "arrived" where the truth is not: the run is
    reached exactly when the true distance is within 0.25 m, and some runs are missed."""
    seen = set()
    for seed in range(30):
        r = run(_open(), _Declares(said=0.3), noise="pose_sigma=0.3,pose_tau=5", noise_seed=seed)
        assert r.status in ("reached", "missed")
        truth = float(np.hypot(*(np.array([6.0, 5.0]) - r.path[-1, :2])))
        assert r.arrival_error == pytest.approx(truth) and (r.status == "reached") == (truth <= 0.25)
        seen.add(r.status)
    assert seen == {"reached", "missed"}
    plain = run(_open(), _Declares())
    assert plain.status == "reached" and plain.arrival_error == pytest.approx(0.0, abs=1e-12)


def test_apf_steers_from_its_estimate():
    """APF descends from where it believes it is: under noise its path and its number of steps differ from
    the noise-free run's (it used to integrate its own steps and never read the estimate)."""
    w = load_factory()
    kw = {"goal": (15.0, 72.0), "max_steps": 200}
    plain = run(w, registry.build("apf"), **kw)
    noisy = [run(w, registry.build("apf"), **kw, noise="harsh", noise_seed=s) for s in range(3)]
    assert all(len(r.path) != len(plain.path) or not np.allclose(r.path, plain.path, atol=0.05) for r in noisy)


def _drive(ch: Channel, legs: int, step: float = 0.3):
    """Drive ``legs`` straight moves of ``step`` m along +x from the origin through ``ch``: the true poses and
    the estimates the planner is told before each move (as :func:`fahp.sim.loop.run` calls them)."""
    pose, truths, estimates = np.zeros(3), [], []
    for _ in range(legs):
        est = ch.estimate(pose, 0.0)
        cmd = np.array([[est[0] + step * np.cos(est[2]), est[1] + step * np.sin(est[2]), est[2]]])
        pose = ch.execute(est, pose, cmd, None)[0][-1]
        truths.append(pose.copy())
        estimates.append(est)
    return np.array(truths), np.array(estimates)


def test_odometry_without_errors_is_the_truth():
    ch = Channel(Noise(estimator="odometry"), 3)
    truths, estimates = _drive(ch, 10)
    assert np.allclose(truths[:, 0], 0.3 * np.arange(1, 11)) and np.allclose(estimates[1:], truths[:-1])
    assert Noise(estimator="odometry").none  # no figure set: the noise-free run


def test_a_wheel_mismatch_bends_the_path_and_dead_reckoning_does_not_see_it():
    """0.01 rad/m of drift: 10 m straight on the odometry bends the true path into an arc of curvature 0.01
    (heading 0.1 rad, 0.5 m off sideways); with scan matching of no error the estimate follows the truth at
    every correction, so its error stays below one correction's share."""
    n = Noise(estimator="odometry", drift=0.01)
    ch = Channel(n, 0)
    k = ch.drift
    assert 0 < abs(k) <= 0.01
    truths, _ = _drive(Channel(n, 0), 34)
    s = 0.3 * 34
    assert truths[-1][2] == pytest.approx(k * s, rel=1e-9)
    assert truths[-1][1] == pytest.approx((1 - np.cos(k * s)) / k, rel=1e-3)
    ch = Channel(n, 0, knows_map=False)
    truths, estimates = _drive(ch, 34)
    err = np.hypot(*(estimates[1:, :2] - truths[:-1, :2]).T)
    assert err.max() < 0.3 * abs(k) * 0.3 + 1e-9  # the drift of one 0.3 m leg, corrected at the next


def test_scan_matching_error_grows_as_a_random_walk_and_the_map_bounds_it():
    """Map-less: the error after n corrections has a spread of about sqrt(n) times the per-correction error;
    with a map the localiser resets it to its own accuracy."""
    n = Noise(estimator="odometry", match_sigma=0.01)
    ends = []
    for seed in range(200):
        truths, estimates = _drive(Channel(n, seed), 101)
        ends.append(estimates[-1, 1] - truths[-2, 1])
    assert np.std(ends) == pytest.approx(0.01 * np.sqrt(100), rel=0.2)
    mapped = Noise(estimator="odometry", match_sigma=0.01, pose_sigma=0.03)
    ends = [(lambda t, e: e[-1, 1] - t[-2, 1])(*_drive(Channel(mapped, seed, knows_map=True), 101)) for seed in range(200)]
    assert np.std(ends) == pytest.approx(0.03, rel=0.2)


def test_the_named_levels_estimate_by_odometry_with_drift_and_vanishing_objects():
    """Both noisy levels dead-reckon with a heading drift and lose whole objects, harsh three times typical;
    a level can still be turned back to the stationary estimate."""
    typical, harsh = LEVELS["typical"], LEVELS["harsh"]
    assert typical.estimator == harsh.estimator == "odometry" and LEVELS["none"].none
    assert (typical.drift, typical.object_dropout) == (0.0125, 0.01)
    assert harsh.drift == pytest.approx(3 * typical.drift) and harsh.match_sigma == pytest.approx(3 * typical.match_sigma)
    n = parse_noise("typical,estimator=stationary,drift=0.01,object_dropout=0.1")
    assert (n.estimator, n.drift, n.object_dropout, n.range_sigma) == ("stationary", 0.01, 0.1, 0.012)
    with pytest.raises(ValueError, match="estimator must be one of"):
        parse_noise("estimator=kalman")
    with pytest.raises(ValueError, match="object_dropout must be < 1"):
        Noise(object_dropout=1.0)


def test_a_vanished_obstacle_is_not_in_the_scan():
    """With object_dropout 0.999 the one box ahead is (almost always) missing: the run drives into it, and
    the judge records the collision."""
    from fahp.sim.shapes import Rect, World

    w = World("box", (0, 0, 10, 10), (Rect(4.0, 4.0, 1.0, 2.0),), (1.0, 5.0, 0.0), (8.0, 5.0))
    seen = run(w, registry.build("fahp"))
    blind = run(w, registry.build("fahp"), noise="object_dropout=0.999", noise_seed=1)
    assert seen.status == "reached" and blind.status == "collision"


def test_without_a_map_the_start_is_the_frame():
    """A planner without a map starts at the origin of its own frame, its start pose (the goal is given in
    it); a localiser's first fix is off by a draw of its accuracy."""
    pose = np.array([3.0, 4.0, 0.5])
    n = LEVELS["typical"]
    assert np.array_equal(Channel(n, 7, knows_map=False).estimate(pose, 0.0), pose)
    fix = Channel(n, 7, knows_map=True).estimate(pose, 0.0)
    assert 0 < np.hypot(*(fix[:2] - pose[:2])) < 0.2


def test_the_odometry_frame_is_the_dead_reckoning_and_never_jumps():
    """A planner with a map is told its odometry pose too: the commanded 0.3 m legs added up from the first
    fix (never corrected), while the localised estimate jumps by a draw of its accuracy at each correction.
    Without a map (or without the odometry estimator) there is no separate frame."""
    ch = Channel(LEVELS["typical"], 5, knows_map=True)
    pose, odoms, estimates = np.zeros(3), [], []
    for _ in range(20):
        est = ch.estimate(pose, 0.0)
        odoms.append(ch.odometry())
        estimates.append(est)
        cmd = np.array([[est[0] + 0.3 * np.cos(est[2]), est[1] + 0.3 * np.sin(est[2]), est[2]]])
        pose = ch.execute(est, pose, cmd, None)[0][-1]
    odoms, estimates = np.array(odoms), np.array(estimates)
    assert np.array_equal(odoms[0], estimates[0])
    legs = np.hypot(*np.diff(odoms[:, :2], axis=0).T)
    assert np.allclose(legs, 0.3) and np.allclose(odoms[:, 2], odoms[0, 2])  # each commanded leg, as commanded
    jumps = np.hypot(*np.diff(estimates[:, :2], axis=0).T) - 0.3
    assert np.abs(jumps).max() > 0.005  # the localised estimate does jump
    assert Channel(LEVELS["typical"], 5, knows_map=False).odometry() is None
    stationary = Channel(parse_noise("typical,estimator=stationary"), 5, knows_map=True)
    stationary.estimate(pose, 0.0)
    assert stationary.odometry() is None
