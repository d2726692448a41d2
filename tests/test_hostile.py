"""Hostile but fair input: every bad input a one-line error, every run bounded.

Command-line cases run the real ``python -m fahp`` in a subprocess with a
30 s limit and 1 GB of address space; they must exit 2 with one line on stderr
and no traceback. API cases assert the exception type and its message.
"""

import json
import math
import os
import resource
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import fahp
from fahp import validate
from fahp.angles import wrap_angle
from fahp.cli import parse_matrix
from fahp.decision import ahp, fuzzy
from fahp.experiments import generate, metrics
from fahp.planners.apf import APF
from fahp.planners.dwa import DWA
from fahp.planners.memory import PointMap
from fahp.planners.route import RoutePlanner, route_planner
from fahp.planners.subgoal import LOOP_REVISITS, Planner, navigate
from fahp.planners.tracker import Tracker, execute, unicycle_baseline
from fahp.planners.unicycle import track_waypoints
from fahp.sim.io import MAX_WORLD_FILE_BYTES, load_world, world_from_dict
from fahp.sim.loop import run as run_loop
from fahp.sim.lrf import candidates
from fahp.sim.raster import MAX_GRID_CELLS, occupancy_grid
from fahp.sim.robot import LRF, Robot, UnicycleLimits
from fahp.sim.shapes import Circle, Rect, World

ROOT = Path(fahp.__file__).resolve().parents[1]
FACTORY = str(ROOT / "data" / "worlds" / "factory.json")
BASE = {"name": "w", "bounds": [0, 0, 20, 20], "obstacles": [], "start": [2, 2, 0], "goal": [18, 18]}


def _limit_memory():
    resource.setrlimit(resource.RLIMIT_AS, (1 << 30, 1 << 30))


def _cli(*args):
    env = {**os.environ, "PYTHONPATH": str(ROOT), "OPENBLAS_NUM_THREADS": "1"}
    return subprocess.run([sys.executable, "-m", "fahp", *args], capture_output=True, text=True, timeout=30,
                          env=env, cwd=ROOT, preexec_fn=_limit_memory)


def _rejects(r, message):
    """Exit 2, exactly one line on stderr, naming the problem, no traceback."""
    assert r.returncode == 2, (r.returncode, r.stdout, r.stderr)
    assert "Traceback" not in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1, r.stderr
    assert message in r.stderr, r.stderr


def _world_file(tmp_path, text, name="w.json"):
    p = tmp_path / name
    p.write_text(text if isinstance(text, str) else json.dumps(text))
    return str(p)


# --------------------------------------------------------------------------- #
# judgement matrices on the command line: overflow and exponent DoS
# --------------------------------------------------------------------------- #
@pytest.mark.parametrize("rm, message", [
    ("1 1e400; 1e-400 1", "entry '1e400' is not a finite number"),
    ("1 1e99999999; 1 1", "exponent is huge"),
    ("1 1e-99999999; 1 1", "exponent is huge"),
    ("1 10; 0.1 1", "must be on Saaty's scale 1/9..9, got 10"),
    ("1 1e-5; 1e5 1", "must be on Saaty's scale 1/9..9"),
    ("1 nan; 1 1", "not a number: 'nan'"),
    ("1 inf; 1 1", "not a number: 'inf'"),
    ("1 1/0; 1 1", "divides by zero"),
    ("1 0x10; 1 1", "not a number"),
])
def test_parse_matrix_rejects_overflow_and_huge_exponents(rm, message):
    with pytest.raises(ValueError, match=message.replace("(", r"\(").replace(".", r"\.")):
        parse_matrix(rm)


def test_parse_matrix_keeps_fractions_and_decimals():
    np.testing.assert_array_equal(parse_matrix("1 4 6; 1/4 1 2; 1/6 1/2 1")[2], [1 / 6, 0.5, 1.0])
    np.testing.assert_array_equal(parse_matrix("1, .25; 4e0 1"), [[1, 0.25], [4, 1]])


@pytest.mark.parametrize("args, message", [
    (["weights", "--rm", "1 1e400; 1e-400 1"], "is not a finite number"),
    (["weights", "--rm", "1 1e99999999; 1 1"], "exponent is huge"),
    (["navigate", FACTORY, "--rm", "1 1e400 1; 1e-400 1 1; 1 1 1"], "is not a finite number"),
    (["weights", "--rm", "1 1; 1 1", "--d", "1e308"], "d must be < 9"),
    (["weights", "--rm", "1 9; 1/9 1", "--d", "9"], "9 - d > 0"),
])
def test_cli_rejects_hostile_matrices(args, message):
    _rejects(_cli(*args), message)


# --------------------------------------------------------------------------- #
# world files
# --------------------------------------------------------------------------- #
def test_cli_rejects_hostile_world_files(tmp_path):
    big_int = json.dumps(BASE).replace('"goal": [18, 18]', '"goal": [18, ' + "1" * 400 + "]")
    cases = [
        (big_int, "integer literal of 400 digits"),
        ("[" * 100_000 + "]" * 100_000, "nested too deeply"),
        (json.dumps(BASE)[:-1] + ', "goal": [3, 3]}', "duplicate key 'goal'"),
        ({**BASE, "bounds": [0, 0, 1e155, 1e155], "goal": [1e154, 1e154]}, "bounds[2] must be within +-1e+06 m"),
        ({**BASE, "bounds": [0, 0, 0.001, 0.001], "start": [4e-4, 5e-4, 0], "goal": [6e-4, 5e-4],
          "robot": {"radius": 1e-4, "sensor_range": 2e-4}}, "bounds must be at least 1 m on each side"),
        ({**BASE, "bounds": [0, 0, 1e-8, 1e-8], "start": [4e-9, 5e-9, 0], "goal": [6e-9, 5e-9],
          "robot": {"radius": 1e-9, "sensor_range": 2e-9}}, "bounds must be at least 1 m on each side"),
    ]
    for i, (text, message) in enumerate(cases):
        _rejects(_cli("navigate", _world_file(tmp_path, text, f"w{i}.json"), "--planner", "dwa"), message)


@pytest.mark.parametrize("path, kind", [("/dev/zero", "character device"), ("/dev/urandom", "character device")])
def test_cli_rejects_devices(path, kind):
    if not os.path.exists(path):
        pytest.skip(f"no {path}")
    _rejects(_cli("navigate", path), f"a world must be a regular file, not a {kind}")


def test_cli_rejects_fifo_and_directory_without_blocking(tmp_path):
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    _rejects(_cli("navigate", str(fifo)), "not a FIFO")
    _rejects(_cli("navigate", str(tmp_path)), "not a directory")


def test_load_world_refuses_oversized_files(tmp_path):
    p = tmp_path / "big.json"
    with open(p, "wb") as f:
        f.truncate(MAX_WORLD_FILE_BYTES + 1)  # sparse: no disk used
    with pytest.raises(ValueError, match=f"at most {MAX_WORLD_FILE_BYTES} bytes, got {MAX_WORLD_FILE_BYTES + 1}"):
        load_world(p)


def test_load_world_names_non_utf8(tmp_path):
    p = tmp_path / "latin.json"
    p.write_bytes(b'{"name": "\xe9"}')
    with pytest.raises(ValueError, match=r"not UTF-8 text \(byte 10\)"):
        load_world(p)


@pytest.mark.parametrize("key, value, message", [
    ("bounds", [0, 0, 2e6, 20], "bounds[2] must be within +-1e+06 m, got 2e+06"),
    ("goal", [18, True], "goal[1] must be a finite number, got True"),
    ("goal", {"x": 1, "y": 2}, "goal must be [x, y] (2 numbers), got {'x': 1, 'y': 2}"),
    ("start", [2, 2, None], "start[2] must be a finite number, got None"),
    ("start", [2, 2, "0"], "start[2] must be a finite number, got '0'"),
    ("obstacles", [{"circle": [5, 5, 1e7]}], "obstacle 0: circle radius must be within +-2e+06 m"),
    ("obstacles", [{"rect": [5, 5, 1, 10 ** 400]}], "rect[3] must be a finite number, got an integer of"),
])
def test_world_values_out_of_range_or_of_the_wrong_type(key, value, message):
    with pytest.raises(ValueError, match=message.replace("[", r"\[").replace("]", r"\]").replace("(", r"\(")
                       .replace(")", r"\)").replace("+", r"\+")):
        world_from_dict({**BASE, key: value})


def test_obstacle_counts_are_bounded_before_any_quadratic_check():
    ring = [[5 + math.cos(a), 5 + math.sin(a)] for a in np.linspace(0, 2 * math.pi, 100_000, endpoint=False)]
    with pytest.raises(ValueError, match="polygons must have at most 20000 vertices in all, got 100000"):
        world_from_dict({**BASE, "obstacles": [{"polygon": ring}]})
    with pytest.raises(ValueError, match="obstacle 0: polygon must have at most 256 vertices, got 1000"):
        world_from_dict({**BASE, "obstacles": [{"polygon": ring[::100]}]})
    with pytest.raises(ValueError, match="at most 10000 obstacles, got 10001"):
        world_from_dict({**BASE, "obstacles": [{"circle": [10, 10, 1]}] * 10_001})


def test_wrong_types_are_type_errors_too():
    with pytest.raises(TypeError, match="goal must be"):
        world_from_dict({**BASE, "goal": "18 18"})
    with pytest.raises(TypeError, match="robot radius must be a finite number, got 'big'"):
        Robot("big", LRF(range=2.0))


def test_huge_heading_is_wrapped_on_load(tmp_path):
    w = world_from_dict({**BASE, "start": [2, 2, 1e18]})
    assert -math.pi <= w.start[2] < math.pi
    assert w.start[2] == wrap_angle(1e18)
    # in range: untouched, bit for bit (no result may change)
    assert world_from_dict({**BASE, "start": [2, 2, -1.5708]}).start[2] == -1.5708
    r = _cli("navigate", _world_file(tmp_path, {**BASE, "start": [2, 2, 1e18]}), "--planner", "ahp")
    assert r.returncode == 0 and "reached" in r.stdout and r.stderr == ""


# --------------------------------------------------------------------------- #
# grids: capped (APF, occupancy) or coarsened (DWA map); fast rasterisation
# --------------------------------------------------------------------------- #
def test_occupancy_grid_is_capped():
    w = World("km", (0, 0, 1000, 1000), (), (1, 1, 0), (999, 999))
    with pytest.raises(ValueError, match="occupancy grid of 10000 x 10000 cells .* exceeds the cap of 5,000,000"):
        occupancy_grid(w, 0.1)
    with pytest.raises(ValueError, match="exceeds the cap"):
        run_loop(w, APF())
    assert occupancy_grid(w, 1.0)[0].shape == (1000, 1000)


def test_cli_apf_on_a_huge_world_is_a_clear_error(tmp_path):
    world = {**BASE, "bounds": [-1e6, -1e6, 1e6, 1e6], "start": [-9e5, 0, 0], "goal": [9e5, 0]}
    _rejects(_cli("navigate", _world_file(tmp_path, world), "--planner", "apf"), "exceeds the cap of 5,000,000 cells")


def test_apf_on_5000_circles_in_200_m_is_bounded():
    rng = np.random.default_rng(0)
    obs = tuple(Circle(*rng.uniform(5, 195, 2), 0.3) for _ in range(5000))
    w = World("many", (0, 0, 200, 200), obs, (1, 1, 0.7), (199, 199))
    occ, xs, ys = occupancy_grid(w, 0.1, pad=1)
    assert occ.size <= MAX_GRID_CELLS
    # the rasteriser agrees with the exact point test, on 20 000 random cells
    rng = np.random.default_rng(1)
    j, i = rng.integers(0, len(ys), 20_000), rng.integers(0, len(xs), 20_000)
    centres = np.column_stack([xs[i], ys[j]])
    outside = ~((centres >= 0) & (centres <= 200)).all(axis=1)
    np.testing.assert_array_equal(occ[j, i], (fahp.sim.clearance.obstacle_index(w, centres) >= 0) | outside)
    assert run_loop(w, APF(max_steps=200)).status in ("reached", "local_minimum", "max_steps")


def test_dwa_map_coarsens_instead_of_allocating_petabytes():
    m = PointMap((-1e6, -1e6, 1e6, 1e6), 0.35)
    assert m.shape[0] * m.shape[1] <= PointMap.MAX_CELLS * 1.001
    assert m._head.size <= PointMap.MAX_BUCKETS * 1.001  # the buckets of the exact queries coarsen too
    m.add([[0.0, 0.0], [5.0, 5.0]])
    np.testing.assert_allclose(m.distance(np.array([[3.0, 4.0]])), [1.0 * math.hypot(2, 1)], rtol=1e-12)
    assert PointMap((0, 0, 30, 84), 0.35).cell == 0.02  # the factory keeps its 2 cm grid


# --------------------------------------------------------------------------- #
# bounded runs
# --------------------------------------------------------------------------- #
WALLED = World("walled", (0, 0, 20, 20), (Rect(0, 9, 20, 2),), (10, 4, 0), (10, 16))


def test_walled_off_world_is_looping_long_before_max_steps():
    r = navigate(WALLED, Planner("fahp", "dist", d=1.5, rotation="printed"), max_steps=10**9)
    assert r.status == "looping"
    assert LOOP_REVISITS * 2 < len(r.path) < 10_000


def test_route_planner_in_a_walled_off_world_is_looping_long_before_max_steps():
    # the wall has no map kind: the route runs through it, the re-plan finds none, the robot circles
    r = run_loop(WALLED, RoutePlanner(route_planner("fahp"), max_steps=10**9))
    assert r.status == "looping"
    assert LOOP_REVISITS * 2 < len(r.path) < 10_000
    assert r.path[:, 1].max() < 9.0  # never through the wall


def test_looping_never_cuts_a_200_step_run():
    # every move is one candidate reach long, so at most every other pose can match:
    r = navigate(WALLED, Planner("fahp", "dist", d=1.5, rotation="printed"), max_steps=2 * (LOOP_REVISITS - 1))
    assert r.status == "max_steps" and r.steps == 2 * (LOOP_REVISITS - 1)


def test_cli_walled_off_world_with_a_billion_steps(tmp_path):
    world = {"name": "walled", "bounds": [0, 0, 20, 20], "obstacles": [{"rect": [0, 9, 20, 2]}],
             "start": [10, 4, 0], "goal": [10, 16]}
    r = _cli("navigate", _world_file(tmp_path, world), "--planner", "ahp", "--max-steps", "1000000000")
    assert r.returncode == 0 and "looping" in r.stdout, (r.stdout, r.stderr)


def test_cli_executing_a_looping_plan_is_bounded_by_the_execution_budget(tmp_path):
    # 2731 decisions, 5 km of looping plan: the unicycle drives 300 s of it (EXECUTE_MAX_TIME), then stops
    world = {"name": "walled", "bounds": [0, 0, 20, 20], "obstacles": [{"rect": [0, 9, 20, 2]}],
             "start": [10, 4, 0], "goal": [10, 16]}
    out = tmp_path / "r.json"
    r = _cli("navigate", _world_file(tmp_path, world), "--planner", "ahp", "--max-steps", "1000000000",
             "--executor", "unicycle", "--out", str(out))
    assert r.returncode == 0 and "looping/max_steps" in r.stdout, (r.stdout, r.stderr)
    saved = json.loads(out.read_text())
    assert saved["status"] == "looping/max_steps" and saved["executor"] == "unicycle"


def test_dwa_does_not_start_for_a_goal_out_of_reach_within_its_budget():
    # reach within max_time = 1 s: v_max * 1 s + goal_tolerance = 0.5 + 0.1 = 0.6 m
    def run(gap):
        return run_loop(World("gap", (0, 0, 4, 4), (), (1, 2, 0), (1 + gap, 2)), DWA(max_steps=10))

    assert run(0.61).status == "max_steps" and len(run(0.61).path) == 1  # out of reach: no cycle
    near = run(0.59)
    assert near.status in ("max_steps", "reached") and len(near.path) > 1  # within reach: it drives
    huge = World("huge", (-1e6, -1e6, 1e6, 1e6), (), (-9e5, 0, 0), (9e5, 0))
    r = run_loop(huge, DWA())
    assert r.status == "max_steps" and r.path.tolist() == [[-9e5, 0.0, 0.0]] and r.v.tolist() == [0.0]
    r = run_loop(huge, RoutePlanner(DWA(), name="DWA+route"))
    assert r.status == "max_steps" and len(r.path) == 1


def test_no_benchmark_or_table8_world_is_out_of_dwa_reach():
    # the early end above changes no result: every such world is well within v_max * max_time
    from fahp.experiments.factory import load_cluttered_factory, load_factory

    reach = Robot().limits.v_max * DWA().max_steps * DWA().dt + DWA().goal_tolerance
    # all 240 default worlds were checked when the rule was added (35.0-40.2 m; 44 s to generate): a sample here
    for w in [*generate.default_worlds(12), load_factory(), load_cluttered_factory()]:
        assert math.dist(w.start[:2], w.goal) < reach / 1.8, w.name  # at most 81 m of 150.1 m


def test_cli_dwa_on_a_huge_empty_world_ends_at_once(tmp_path):
    world = {**BASE, "bounds": [-1e6, -1e6, 1e6, 1e6], "start": [-9e5, 0, 0], "goal": [9e5, 0]}
    r = _cli("navigate", _world_file(tmp_path, world), "--planner", "dwa")
    assert r.returncode == 0 and "DWA on w: max_steps" in r.stdout and "decisions 0" in r.stdout, r


@pytest.mark.parametrize("planner, steps, status, samples", [
    ("apf", "7", "max_steps", None), ("dwa", "20", "max_steps", 21), ("unicycle", "40", "max_steps", 41),
    ("dwa", "12", "max_steps", 1),  # 12 cycles reach 0.5 m/s * 1.2 s + 0.1 m = 0.7 m < 1 m: no cycle is run
])
def test_cli_max_steps_bounds_the_baselines(tmp_path, planner, steps, status, samples):
    # the goal is 1 m behind the robot: turning round takes longer than the capped runs
    world = {**BASE, "start": [10, 10, 3.14159], "goal": [11, 10]}
    out = tmp_path / "r.json"
    r = _cli("navigate", _world_file(tmp_path, world), "--planner", planner, "--max-steps", steps, "--out", str(out))
    assert r.returncode == 0 and f": {status}" in r.stdout, (r.stdout, r.stderr)
    saved = json.loads(out.read_text())
    assert saved["status"] == status and saved["max_steps"] == int(steps)
    if samples is not None:  # DWA: 20 cycles of 0.1 s; unicycle: 40 samples of 0.05 s; each + the start
        assert len(saved["path"]) == samples


def test_unicycle_baseline_horizon_is_bounded():
    w = World("far", (0, 0, 2000, 20), (), (1, 10, 0), (1999, 10))
    r = unicycle_baseline(w, max_steps=400)  # 20 s of samples
    assert r.status == "max_steps"
    assert r.path.shape[0] <= 20.0 / 0.05 + 2
    with pytest.raises(ValueError, match="max_steps must be an integer >= 1, got 0"):
        unicycle_baseline(w, max_steps=0)
    with pytest.raises(ValueError, match="max_steps must be an integer >= 1, got 0"):
        Tracker(max_steps=0)


def test_execution_has_a_total_time_budget():
    loop = navigate(WALLED, Planner("fahp", "dist", d=1.5, rotation="printed"), max_steps=10**9)
    ex = execute(WALLED, loop, max_time=30.0)
    assert ex.status == "looping/max_steps" and ex.duration <= 30.0 + 1e-9  # the plan looped, its execution ran out
    with pytest.raises(ValueError, match="t_max must be > 0, got -1"):
        track_waypoints([[1, 1]], [0, 0, 0], t_max=-1)


# --------------------------------------------------------------------------- #
# AHP / fuzzy AHP numerics
# --------------------------------------------------------------------------- #
def test_consistency_of_an_extreme_but_consistent_matrix():
    c = ahp.consistency([[1, 1e300], [1e-300, 1]])
    assert c.lambda_max == pytest.approx(2.0, abs=1e-12)
    c3 = ahp.consistency([[1, 1e100, 1e200], [1e-100, 1, 1e100], [1e-200, 1e-100, 1]])
    assert c3.lambda_max == pytest.approx(3.0, abs=1e-9) and c3.consistent
    assert ahp.consistency(fahp.RM_DIST).cr == pytest.approx(0.00793, abs=5e-6)


@pytest.mark.parametrize("a, d, message", [
    (9, 9, "9 - d > 0"), (9, 12, "must be < 9"), (1, 1e308, "must be < 9"),
    (2, float("nan"), "d must be a finite number, got nan"), (2, "1", "d must be a finite number, got '1'"),
    ("2", 1, "judgement must be a finite number, got '2'"),
])
def test_tfn_checks_d_against_the_scale(a, d, message):
    with pytest.raises(ValueError, match=message.replace("(", r"\(").replace(")", r"\)")):
        fuzzy.tfn(a, d)


def test_extent_weights_requires_a_reciprocal_fuzzy_matrix():
    mf = fuzzy.fuzzify(fahp.RM_DIST, 0.5)
    bad = mf.copy()
    bad[0, 1] = (1, 2, 3)
    with pytest.raises(ValueError, match=r"not reciprocal: m\[0,1\] \* m\[1,0\] = 0\.5"):
        fuzzy.extent_weights(bad)
    bad = mf.copy()
    bad[1, 1] = (2, 2, 2)
    with pytest.raises(ValueError, match=r"diagonal must be \(1, 1, u\), got \(2, 2, 2\) at \(1, 1\)"):
        fuzzy.extent_weights(bad)
    # every reading of the package still passes
    for kw in ({"equal": "both"}, {"diagonal": "table4"}, {"equal": "crisp"}):
        fuzzy.extent_weights(fuzzy.fuzzify(fahp.RM_SAFETY, 1.0, **kw))


# --------------------------------------------------------------------------- #
# API: wrong types name the problem
# --------------------------------------------------------------------------- #
def _gen():
    yield from (1.0, 2.0)


@pytest.mark.parametrize("value, message", [
    ({"a": 1}, "must be an array of numbers, got dict"),
    ({1, 2}, "must be an array of numbers, got set"),
    (_gen(), "must be an array of numbers, got generator"),
    ([1 + 2j, 1], "must be an array of real numbers, got complex numbers"),
    (None, "must be an array of numbers, got NoneType"),
    ([[1, 2], [3]], "must be a rectangular array of numbers, got a ragged list"),
    ([True, False], "must be an array of real numbers, got booleans"),
    (np.ma.masked_array([1.0, 2.0], mask=[0, 1]), "must be an array of numbers, got MaskedArray"),
    (["1", "2"], "must be an array of real numbers, got strings"),
    ([], "must not be empty"),
    ([1.0, np.nan], "must be finite, got NaN or infinity"),
])
def test_alternative_weights_rejects_what_numpy_would_mangle(value, message):
    with pytest.raises(ValueError, match=message):
        ahp.alternative_weights(value)


@pytest.mark.parametrize("value", [{"a": 1}, {1, 2}, None, 1 + 2j, [[1, 2], [3]], [True]])
def test_wrong_types_are_type_errors(value):
    with pytest.raises(TypeError):
        ahp.check_judgement_matrix(value)


@pytest.mark.parametrize("benefit", ["no", "yes", 0, 1, None])
def test_benefit_must_be_a_bool(benefit):
    with pytest.raises(TypeError, match=f"benefit must be True or False, got {benefit!r}"):
        ahp.alternative_weights([1.0, 2.0], benefit=benefit)


def test_decide_orientation_and_sign():
    a = [[0.5, 0.2, 0.1], [0.3, 0.3, 0.3], [0.2, 0.5, 0.6]]
    w = [0.2, 0.3, 0.5]
    with pytest.raises(ValueError, match=r"3 sequences of length 3 are ambiguous \(rows or columns\?\)"):
        ahp.decide(a, w)
    assert ahp.decide(np.array(a), w).index == 2  # an array: one row per alternative
    cols = [np.array([0.5, 0.5]), np.array([0.1, 0.9]), np.array([0.7, 0.3])]
    assert ahp.decide(cols, w).index == ahp.decide(np.column_stack(cols), w).index == 1
    with pytest.raises(ValueError, match="objective weights must be >= 0, got min -0.5"):
        ahp.decide(np.array(a), [1.0, 0.5, -0.5])
    with pytest.raises(ValueError, match="alternative weights must be >= 0, got min -0.1"):
        ahp.decide(np.array([[0.5, -0.1, 0.6]]), w)


@pytest.mark.parametrize("call, message", [
    (lambda: LRF(beams=2.0), "beams must be an integer, got 2.0"),
    (lambda: LRF(beams=True), "beams must be an integer, got True"),
    (lambda: APF(max_steps=0), "APF max_steps must be an integer >= 1, got 0"),
    (lambda: DWA(v_samples=1), "v_samples must be an integer >= 2, got 1"),
    (lambda: DWA(smoothing="yes"), "smoothing must be True or False, got 'yes'"),
    (lambda: UnicycleLimits(v_max=-1), "v_max must be > 0, got -1"),
    (lambda: navigate(WALLED, Planner("ahp"), max_steps=1.5), "max_steps must be an integer, got 1.5"),
    (lambda: navigate(WALLED, Planner("ahp"), max_steps=0), "max_steps must be an integer >= 1, got 0"),
    (lambda: candidates({"x": 1}, 2.0), "pose must be [x, y, heading], got {'x': 1}"),
    (lambda: candidates([1, 2, 1j], 2.0), "pose[2] must be a finite number, got 1j"),
    (lambda: track_waypoints([[1, 1]], [0, 0, None]), "start_pose[2] must be a finite number, got None"),
    (lambda: fahp.sim.judge.check_path(WALLED, [[1, 1], [2]], 0.3), "ragged"),
    (lambda: generate.generate_world(-1), "seed must be an integer >= 0, got -1"),
])
def test_every_module_uses_the_one_message_style(call, message):
    with pytest.raises(ValueError, match=message.replace("[", r"\[").replace("]", r"\]")):
        call()


def test_validate_pose_wraps_only_out_of_range_headings():
    assert validate.pose([0, 0, 3.0], "p")[2] == 3.0
    assert validate.pose([0, 0, math.pi], "p")[2] == -math.pi
    assert validate.pose(np.array([0, 0, -1e18]), "p")[2] == wrap_angle(-1e18)
    assert validate.pose([1, 2], "goal", sizes=(2, 3)).tolist() == [1.0, 2.0]


# --------------------------------------------------------------------------- #
# result files never hold NaN
# --------------------------------------------------------------------------- #
def test_dumps_result_writes_null_for_nan():
    text = metrics.dumps_result({"status": "x", "min_clearance": float("nan"), "weights": [1.0, float("inf")],
                                 "path": [[0.0, float("nan"), 1.0]]})
    assert "NaN" not in text and "Infinity" not in text
    d = json.loads(text)
    assert d["min_clearance"] is None and d["weights"] == [1.0, None] and d["path"] == [[0.0, None, 1.0]]


def test_validate_pose_float_array_path_matches_the_general_one():
    """A float64 array (the navigation loops' own pose) takes a shortcut: same values, same errors."""
    for p in ([1.5, -2.0, 3.0], [0.0, -0.0, math.pi], [1.0, 2.0, -7.5], [3.0, 4.0]):
        sizes = (2, 3)
        a, b = validate.pose(np.array(p), "p", sizes), validate.pose(list(p), "p", sizes)
        assert a.tobytes() == b.tobytes()
    arr = np.array([1.0, 2.0, 0.5])
    assert validate.pose(arr, "p") is not arr  # a copy: the caller's array is never aliased
    for bad, message in (([1.0, np.nan, 0.0], r"p\[1\] must be a finite number, got nan"),
                         ([1.0, 2.0, np.inf], r"p\[2\] must be a finite number, got inf")):
        with pytest.raises(ValueError, match=message):
            validate.pose(np.array(bad), "p")
    with pytest.raises(ValueError, match="3 numbers"):
        validate.pose(np.zeros(4), "p")
