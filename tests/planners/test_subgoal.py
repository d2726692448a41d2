import numpy as np
import pytest

import fahp
from fahp.decision.safety import safety_margin
from fahp.experiments import metrics, sensitivity
from fahp.experiments.factory import factory_world, load_factory
from fahp.planners.shortest import shortest_path
from fahp.planners.subgoal import (
    Planner,
    candidate_radii,
    evaluate,
    feasible_beams,
    navigate,
    objectives,
    paper_runs,
    search,
    trace,
)
from fahp.sim.io import world_from_dict
from fahp.sim.judge import check_path
from fahp.sim.lrf import scan
from fahp.sim.oracle import Oracle
from fahp.sim.robot import LRF, Robot
from fahp.sim.shapes import Circle, World


@pytest.fixture(scope="module")
def factory():
    return load_factory()


@pytest.fixture(scope="module")
def runs(factory):
    return paper_runs(factory)


def test_factory_json_is_what_fahp_factory_builds(factory):
    assert fahp.sim.io.world_to_dict(factory_world()) == fahp.sim.io.world_to_dict(factory)


@pytest.mark.parametrize("name", ["AHP_dist", "AHP_safety", "FAHP_dist", "FAHP_safety"])
def test_four_factory_runs_never_touch_and_step_the_model_reach(runs, factory, name):
    p, r = runs[name]
    assert r.contact is None and r.status in ("reached", "max_steps")
    # The sensed rule keeps a millimetre more than the body's radius from everything.
    assert check_path(factory, r.path[:, :2], factory.robot.radius) >= factory.robot.radius + fahp.model.SENSE_FLOOR
    # Every move turns in place (length 0) or drives the candidates' reach (but the last one, to the target).
    steps = np.hypot(*np.diff(r.path[:, :2], axis=0).T)
    reach = fahp.model.candidate_reach(0.3, 2.0, factory.robot.sensor.resolution)
    last = -1 if r.status == "reached" else len(steps)
    assert np.all(np.isclose(steps[:last], 0.0) | np.isclose(steps[:last], reach))
    if r.status == "reached":
        np.testing.assert_allclose(r.path[-1, :2], factory.goal)
        assert shortest_path(factory).length <= metrics.path_length(r.path)


def test_the_paper_factory_runs_all_reach_nearly_straight(runs):
    """The paper's four rows reach the factory's target on the model (fitted to Table 8's pattern,
    notebook 04), each within 10 % of the 78 m from start to target."""
    assert {n: r.status for n, (p, r) in runs.items()} == dict.fromkeys(runs, "reached")
    assert all(metrics.path_length(r.path) < 1.1 * 78 for _, r in runs.values())


def test_same_inputs_give_identical_paths(factory):
    p = Planner("fahp", "dist", d=1.5, rotation="printed")
    a, b = navigate(factory, p), navigate(factory, p)
    assert np.array_equal(a.path, b.path) and a.status == b.status


def test_safety_first_is_safer_than_distance_first(runs):
    s = {n: metrics.safety_score(r.subgoal_safety, r.sm_max) for n, (p, r) in runs.items()}
    assert s["FAHP_safety"] >= s["FAHP_dist"]


def test_objectives_hand_computed():
    pose = np.array([0.0, 0.0, 0.0])
    rel = np.array([0.0, np.pi / 2])  # candidates at (2, 0) and (0, 2)
    o1, o2 = objectives(pose, (5.0, 0.0), rel, 2.0, "turn")
    np.testing.assert_allclose(o1, [3.0, np.hypot(5, 2)])
    np.testing.assert_allclose(o2, [0.0, np.pi / 2])
    _, o2p = objectives(pose, (5.0, 0.0), rel, 2.0, "printed")
    np.testing.assert_allclose(o2p, [0.0, np.arctan2(2, 5)], atol=1e-12)
    # A rotated robot: the same geometry seen from heading pi/2.
    o1r, o2r = objectives(np.array([0.0, 0.0, np.pi / 2]), (0.0, 5.0), rel - np.pi / 2, 2.0, "printed")
    np.testing.assert_allclose(o1r, [np.hypot(5, 2), 3.0])


def test_cycle_weights_equal_alternative_weights(factory):
    from fahp.sim.lrf import scan

    for rotation in ("turn", "printed"):
        p = Planner("ahp", "dist", rotation=rotation)
        pose = np.array([18.25, 36.5, -np.pi / 2])
        ev = evaluate(p, pose, scan(factory, pose), factory.goal, Robot(), 2.0, 2.0)
        o, w = ev.objectives.T, ev.w_alter.T
        eps = fahp.model.cost_epsilon(0.3, 2.0)
        for j, benefit in enumerate((False, False, True)):
            np.testing.assert_allclose(w[j], fahp.alternative_weights(o[j], benefit, epsilon=eps[j]), rtol=1e-12)
        assert (o[1] == 0).any() == (rotation == "turn")  # the straight-ahead beam is an alternative here


def test_pure_distance_picks_the_free_beam_nearest_the_target():
    lrf = LRF()
    pose = np.array([0.0, 0.0, 0.0])
    ranges = np.full(lrf.beams, 2.0)
    p = Planner.from_weights([1.0, 0.0, 0.0])
    ev = evaluate(p, pose, ranges, (0.0, 10.0), Robot())
    assert ev.choice == 500  # +90 deg points at the target
    reach = fahp.model.candidate_reach(0.3, 2.0, lrf.resolution)
    np.testing.assert_allclose(ev.points[500], (0.0, reach), atol=1e-12)  # at the model's reach
    ranges[400:] = 1.0  # block the left quarter: the best free beam is the zone's last one
    ev = evaluate(p, pose, ranges, (0.0, 10.0), Robot())
    assert ev.choice == 399
    ranges[390:400] = 1.99  # not free: a candidate needs its beam to read the sensing range
    assert evaluate(p, pose, ranges, (0.0, 10.0), Robot()).choice == 389


def test_goal_within_range_and_visible_is_reached_straight():
    w = world_from_dict({"name": "box", "bounds": [0, 0, 3, 3], "obstacles": [], "start": [1.5, 1.5, 0.0],
                         "goal": [2.6, 2.6], "robot": {"radius": 0.3, "sensor_range": 2.5}})
    r = navigate(w, Planner(method="ahp"), max_steps=5)
    # no decision: it turns to face the goal, rescans, and drives straight there
    assert r.status == "reached" and r.decisions == 0 and len(r.path) == 3
    np.testing.assert_allclose(r.path[1], [1.5, 1.5, np.pi / 4])


def test_blocked_status():
    # A wall 1.5 m ahead and side walls 1.5 m away: no beam is free up to the 2 m range.
    w = world_from_dict({"name": "pen", "bounds": [0, 0, 3, 20], "obstacles": [{"rect": [0, 2.5, 3, 1]}],
                         "start": [1.5, 1.0, 1.5708], "goal": [1.5, 18.0]})
    r = navigate(w, Planner(method="ahp"), max_steps=20)
    assert r.status == "blocked" and r.decisions == 0


def test_max_steps_status(factory):
    r = navigate(factory, Planner("ahp", "dist"), max_steps=3)
    assert r.status == "max_steps" and r.decisions == 3


@pytest.mark.parametrize("kw, message", [({"method": "rrt"}, "method must be"), ({"rotation": "x"}, "rotation must be"),
                                         ({"rm": np.ones((4, 4)).tolist()}, "3x3"), ({"rm": [[1, 4], [1, 1]]}, "not reciprocal")])
def test_bad_planner_config_raises(kw, message):
    with pytest.raises(ValueError, match=message):
        Planner(**kw)


def test_inconsistent_planner_warns_or_raises():
    bad = [[1, 4, 1 / 2], [1 / 4, 1, 2], [2, 1 / 2, 1]]
    with pytest.warns(fahp.InconsistentJudgementWarning):
        Planner(method="ahp", rm=bad)
    with pytest.raises(fahp.InconsistentJudgementError):
        Planner(method="ahp", rm=bad, strict=True)


def test_sensitivity_tables_structure():
    ds = np.round(np.arange(0.5, 1.51, 0.1), 1)
    t = sensitivity.rank_table(sensitivity.fahp_planners(fahp.RM_DIST, ds, rotation="turn", o1="distance"))
    assert list(t.columns[:4]) == ["d", "rank", "alternative", "angle_deg"]
    assert len(t) == 5 * len(ds) and set(t["rank"]) == {1, 2, 3, 4, 5}
    # Angles follow Eq. 11 from the heading -49.60 deg; alternative 251 is straight ahead.
    np.testing.assert_allclose(t.angle_deg, np.round(-139.6 + 0.36 * (t.alternative - 1), 2), atol=1e-9)
    top = t[t["rank"] == 1].set_index("d")["alternative"]
    assert top[0.5] == 184 and top[1.5] == 251  # Table 5's two regimes (the turn reading of O2 switches)
    assert sensitivity.three_gap_free().sum() == 466


def test_pairwise_matrices_and_the_deprecated_entries_choose_as_evaluate(factory):
    from fahp.planners import subgoal as module
    from fahp.sim.lrf import scan

    for pose in ([18.25, 36.5, -np.pi / 2], [15.0, 60.0, -1.2], [13.0, 20.0, -2.0]):
        ranges = scan(factory, pose)
        for rotation in ("turn", "printed"):
            p = Planner("ahp", "dist", rotation=rotation)
            ev = evaluate(p, pose, ranges, factory.goal, Robot())
            assert ev.choice_safety == ev.objectives[list(ev.alternatives).index(ev.choice), 2]
            assert evaluate(p, pose, ranges, factory.goal, Robot(), pairwise=True).choice == ev.choice
            reach, free_at = p.radii(Robot())[0]
            with pytest.warns(DeprecationWarning, match=r"subgoal\.decision is deprecated; use evaluate"):
                beam, safety = module.decision(p, np.asarray(pose), ranges, factory.goal, reach, free_at, 0.3, LRF())
            assert (beam, safety) == (ev.choice, ev.choice_safety)
    with pytest.warns(DeprecationWarning, match="Evaluation"):
        assert module.Decision is fahp.planners.cycle.Evaluation
    with pytest.raises(AttributeError, match="no attribute 'Nothing'"):
        module.Nothing


def test_bad_scan_raises():
    p = Planner(method="ahp")
    with pytest.raises(ValueError, match="shape"):
        evaluate(p, [0, 0, 0], np.ones(10), (1, 1), Robot())
    with pytest.raises(ValueError, match="finite"):
        evaluate(p, [0, 0, 0], np.full(501, np.nan), (1, 1), Robot())


READINGS = [dict(equal=e, inverse=i, diagonal=g) for e in ("table4", "both", "crisp") for i in ("chang", "printed")
            for g in ("crisp", "table4")]


@pytest.mark.parametrize("reading", READINGS, ids=lambda r: "-".join(r.values()))
@pytest.mark.parametrize("method, d", [("ahp", None), ("fahp", 0.5), ("fahp", 1.5), ("buckley", 0.8), ("fahp", None)])
@pytest.mark.parametrize("rm", [fahp.RM_DIST, fahp.RM_SAFETY])
def test_planner_weights_are_objective_weights(method, d, reading, rm):
    p = Planner(method=method, rm=rm, d=d, **reading)
    expected = fahp.objective_weights(rm, method, None if method == "ahp" else (fahp.model.D if d is None else d),
                                      **reading)
    np.testing.assert_array_equal(p.weights, expected)  # the one dispatcher, bit for bit


def test_planner_d_applies_to_fuzzy_methods_only():
    with pytest.raises(ValueError, match="d applies to the fuzzy methods only, got d = 123"):
        Planner(method="ahp", d=123)
    assert Planner(method="ahp").d is None and Planner(method="fahp").d == fahp.model.D
    with pytest.raises(ValueError, match="needs a fuzzification factor"):
        fahp.objective_weights(fahp.RM_DIST, "buckley")
    with pytest.raises(ValueError, match="method must be one of"):
        fahp.objective_weights(fahp.RM_DIST, "extent", 1.0)
    with pytest.raises(ValueError, match="diagonal must be one of"):
        Planner(method="fahp", diagonal="x")


def test_diagonal_reading_reaches_the_planner():
    a = Planner(method="fahp", rm=fahp.RM_SAFETY, d=1.5, equal="both", diagonal="table4")
    b = Planner(method="fahp", rm=fahp.RM_SAFETY, d=1.5, equal="both")
    np.testing.assert_array_equal(a.weights, fahp.objective_weights(fahp.RM_SAFETY, "fahp", 1.5, equal="both", diagonal="table4"))
    assert not np.array_equal(a.weights, b.weights)


def test_from_weights():
    p = Planner.from_weights([0.89, 0.11, 0.0], name="w", rotation="printed")
    assert p.method == "given" and p.rm is None and p.consistency is None and p.name == "w"
    np.testing.assert_array_equal(p.weights, [0.89, 0.11, 0.0])
    assert not p.weights.flags.writeable
    for bad in ([1, 0], [1, -1, 0], [0, 0, 0], [1, np.nan, 0]):
        with pytest.raises(ValueError, match="given weights must be 3 finite non-negative numbers"):
            Planner.from_weights(bad)
    with pytest.raises(ValueError, match="takes no rm and no d"):
        Planner(method="given", given=(1.0, 0.0, 0.0), rm=fahp.RM_DIST)
    with pytest.raises(ValueError, match="need method 'given'"):
        Planner(method="ahp", given=(1.0, 0.0, 0.0))


def test_preferences_are_the_one_constant():
    from fahp.decision import ahp
    from fahp.planners import subgoal as planner

    assert planner.PREFERENCES[Planner.preference] is ahp.RM_DIST is fahp.RM_DIST
    assert Planner().rm == ahp.RM_DIST and Planner().name == "FAHP_dist"
    assert planner.PREFERENCES["safety"] is ahp.RM_SAFETY is fahp.RM_SAFETY


# ---------------------------------------------------------------------------
# The adaptive candidate radius
# ---------------------------------------------------------------------------


def pillar_row(sx=1.5):
    """A row of pillars (radius 0.15 m) across a 10 m hall with 0.8 m gaps; the robot (0.6 m wide) must pass one."""
    xs = np.arange(0, 10, 2 * 0.15 + 0.8) + 0.8 + 0.15
    obs = tuple(Circle(float(x), 5.0, 0.15, kind="pillar") for x in xs if x + 0.15 < 10)
    return World("row", (0, 0, 10, 10), obs, (sx, 1.0, np.pi / 2), (5.0, 9.0))


def dense_field():
    """A field of small pillars (benchmark world gen-0203-dense) where the fixed radius is blocked."""
    from fahp.experiments.generate import generate_world

    return generate_world(203, kind="dense")


def test_adaptive_radius_passes_where_the_fixed_one_is_blocked():
    w = dense_field()
    fixed = navigate(w, Planner("fahp", "dist"), max_steps=200)
    adaptive = navigate(w, Planner("fahp", "dist", adaptive=True), max_steps=200)
    assert fixed.status == "blocked"
    assert adaptive.status == "reached"
    check_path(w, adaptive.path[:, :2], w.robot.radius)
    steps = np.hypot(*np.diff(adaptive.path[:, :2], axis=0).T)[:-1]  # the last move goes straight to the goal
    reach = fahp.model.candidate_reach(0.3, 2.0, w.robot.sensor.resolution)
    assert np.all(np.isclose(steps, 0.0) | np.isclose(steps, reach) | np.isclose(steps, 1.0) | np.isclose(steps, 0.6))
    assert np.any(np.isclose(steps, 1.0) | np.isclose(steps, 0.6))  # it did shrink the radius


def test_adaptive_radius_is_off_by_default_and_changes_nothing_when_not_needed(factory):
    assert Planner().adaptive is False
    p = Planner("fahp", "dist", d=1.5, rotation="printed")
    a = navigate(factory, p)
    b = navigate(factory, Planner("fahp", "dist", d=1.5, rotation="printed", adaptive=True))
    assert a.status == "reached"
    if b.status == a.status and len(a.path) == len(b.path):  # r_s always had an alternative
        assert np.array_equal(a.path, b.path)


def test_sensed_radii_keep_the_body_inside_what_was_scanned():
    robot = Robot()
    r0, kappa = fahp.model.sensed_clearance(0.3, robot.sensor.resolution)
    inner = 2.0 - (r0 + 2.0 * kappa)
    assert inner == pytest.approx(1.67387, abs=1e-5)
    radii = Planner(adaptive=True).radii(robot)
    np.testing.assert_allclose(radii, [(inner, 2.0), (1.0, 1.0 + 2.0 - inner), (0.6, 0.6 + 2.0 - inner)])
    assert Planner().radii(robot) == radii[:1]
    assert Planner(feasibility="oracle", adaptive=True).radii(robot) == ((2.0, 2.0), (1.0, 1.0), (0.6, 0.6))
    # a margin moves the candidates in by itself, and by the length error a move may have (model.STRETCH)
    reach = Planner(margin=0.1).radii(robot)[0][0]
    assert reach == pytest.approx((inner - 0.1 * (1 + 1e-6)) / 1.045)
    r0m, _ = fahp.model.sensed_clearance(0.4, robot.sensor.resolution)
    assert reach * (1 + fahp.model.STRETCH) + r0m + 2.0 * kappa == pytest.approx(2.0)  # stretched, still inside
    inner_m = 2.0 - (r0m + 2.0 * kappa)
    np.testing.assert_allclose(Planner(margin=0.1, adaptive=True).radii(robot),
                               [(reach, 2.0), (1.0, 1.045 + 2.0 - inner_m), (0.6, 0.6 * 1.045 + 2.0 - inner_m)])
    with pytest.raises(ValueError, match="leaves no room"):
        Planner().radii(Robot(0.95, LRF(range=1.9)))


def test_candidate_radii():
    assert candidate_radii(2.0, 0.6) == (2.0, 1.0, 0.6)
    assert candidate_radii(4.0, 0.6) == (4.0, 2.0, 1.0, 0.6)
    assert candidate_radii(2.0, 1.0) == (2.0, 1.0)
    assert candidate_radii(2.0, 3.0) == (2.0,)


def test_subgoal_evaluates_the_objectives_at_the_reduced_radius():
    w = dense_field()
    p = Planner("fahp", "dist", adaptive=True)
    pose = navigate(w, Planner("fahp", "dist"), max_steps=200).path[-1]  # where the fixed radius is blocked
    lrf = LRF()
    ranges = scan(w, pose, lrf)
    feasible = lambda reach, free_at: feasible_beams(Oracle(w), w.robot, pose, ranges, free_at)
    assert search(Planner("fahp", "dist"), pose, ranges, w.goal, w.robot, feasible).choice is None
    step = search(p, pose, ranges, w.goal, w.robot, feasible)
    assert step.choice is not None and step.reach < 1.6
    assert np.hypot(*(step.subgoal[:2] - pose[:2])) == pytest.approx(step.reach)
    # The same choice as one decision cycle at that radius with the same feasibility mask.
    free = ranges >= step.free_at - 1e-9
    feas = feasible(step.reach, step.free_at)
    ev = evaluate(p, pose, ranges, w.goal, w.robot, step.reach, step.free_at, feasible=feas)
    assert ev.choice == step.choice
    sm = safety_margin(free, lrf.resolution, step.reach, w.robot.radius)
    assert step.choice_safety == pytest.approx(sm[step.choice]) and step.safety[step.choice] == step.choice_safety
    check_path(w, np.array([pose[:2], step.subgoal[:2]]), w.robot.radius)
    from fahp.planners import subgoal as module
    with pytest.warns(DeprecationWarning, match="search"):
        old = module.subgoal(p, pose, ranges, w.goal, w.robot, feasible)
    assert (old.beam, old.reach, old.safety) == (step.choice, step.reach, step.choice_safety)
    np.testing.assert_array_equal(old.pose, step.subgoal)


def test_trace_keeps_every_decision_of_the_run_and_evaluate_recomputes_it(factory):
    p = Planner("fahp", "dist")
    r, decisions, evs = trace(factory, p, max_steps=20)
    assert decisions is evs and len(evs) == r.decisions == 20
    np.testing.assert_array_equal(r.path, navigate(factory, p, max_steps=20).path)
    for d, sm in zip(decisions, r.subgoal_safety):
        assert any(np.array_equal(d.pose, q) for q in r.path)
        assert d.safety[d.choice] == d.choice_safety == sm
        assert d.feasible[d.choice] and d.refused[d.choice] == ""
        again = evaluate(p, d.pose, d.ranges, d.target, factory.robot, d.reach, d.free_at, d.feasible)
        assert again.choice == d.choice and np.array_equal(again.scores, d.scores)
        np.testing.assert_array_equal(again.subgoal, d.subgoal)
    assert any(not d.feasible.all() for d in decisions)  # the scan's hits did block some moves


def test_adaptive_planner_never_collides_in_dense_fields():
    from fahp.experiments.generate import generate_world

    for seed in (200, 201):
        w = generate_world(seed, kind="dense")
        r = navigate(w, Planner("fahp", "dist", rotation="printed", adaptive=True), max_steps=80)
        check_path(w, r.path[:, :2], w.robot.radius)


def test_bad_adaptive_settings_raise():
    with pytest.raises(TypeError, match="adaptive must be True or False, got 1"):
        Planner(adaptive=1)
    with pytest.raises(ValueError, match="min_radius must be > 0, got -1"):
        Planner(adaptive=True, min_radius=-1.0)
    with pytest.raises(TypeError, match="min_radius must be a finite number, got True"):
        Planner(adaptive=True, min_radius=True)
    p = Planner(adaptive=True, min_radius=0.5)
    w = pillar_row()
    with pytest.raises(ValueError, match=r"min_radius must be >= 2 robot radii \(0.6 m\), got 0.5"):
        navigate(w, p, max_steps=5)


def test_excess_o1_hand_computed():
    pose, ranges = np.zeros(3), np.full(LRF().beams, 2.0)
    p = Planner(o1="excess")
    o = evaluate(p, pose, ranges, np.array([20.0, 0.0]), Robot(), 1.0, 1.0).objectives.T
    # straight ahead leaves 19 m, the least any move of 1 m can; at +-90 deg sqrt(20^2 + 1) m
    np.testing.assert_allclose(o[0][[250, 500, 0]], [0.0, np.sqrt(401) - 19, np.sqrt(401) - 19], atol=1e-12)
    assert o[0].min() >= 0
    o = evaluate(p, pose, ranges, np.array([0.5, 0.0]), Robot(), 1.0, 1.0).objectives.T
    np.testing.assert_allclose(o[0][[250, 500]], [0.5, np.sqrt(1.25)])  # goal within reach: the distance itself
    with pytest.raises(ValueError, match="o1 must be one of"):
        Planner(o1="progress")


def test_excess_o1_keeps_heading_for_a_far_target():
    """Eq. 14's distances differ by a few per cent 20 m from the target and the turn of O2 decides; the excess
    does not fade with the distance (FAHP_safe's judgements, the target 60 degrees to the left, an open scan)."""
    from fahp import model

    ranges = np.full(LRF().beams, 2.0)
    bearing = {}
    for o1 in ("distance", "excess"):
        p = Planner("fahp", rm=model.SAFE_RM, o1=o1, rotation="turn")  # the turn decides what Eq. 14 leaves
        for far in (3.0, 20.0):
            ev = evaluate(p, np.zeros(3), ranges, (far * np.cos(np.pi / 3), far * np.sin(np.pi / 3)), Robot())
            bearing[o1, far] = np.degrees(ev.angles[ev.choice])
    assert abs(bearing["distance", 3.0] - 60) < 2 and abs(bearing["distance", 20.0]) < 1e-9  # drives straight on
    assert abs(bearing["excess", 3.0] - 60) < 1 and abs(bearing["excess", 20.0] - 60) < 1


def test_fahp_safe_weighs_the_move_clearance_and_keeps_the_margin(factory):
    from fahp import model
    from fahp.planners import registry

    p = registry.build("fahp_safe")
    assert p.name == "FAHP_safe" and p.o3 == "clearance" and p.margin == model.MARGIN and p.adaptive
    assert p.o1 == model.SAFE_DISTANCE == "excess"
    assert p.weights[2] > 0.4 and p.sm_max == model.CLEARANCE_CAP
    r, decisions, evs = trace(factory, p, max_steps=40)
    for d, ev in zip(decisions, evs):
        o3 = ev.objectives[:, 2]
        assert np.all((o3 > model.MARGIN) & (o3 <= model.CLEARANCE_CAP + 1e-12))
    assert check_path(factory, r.path[:, :2], 0.3) >= 0.3 + model.MARGIN
    with pytest.raises(ValueError, match="o3 must be one of"):
        Planner(o3="gap")


def test_a_move_never_ends_beyond_the_reach_of_the_estimate_it_starts_from():
    """The sub-goal is chosen in the frame of one pose estimate and driven from the next: when the estimate
    has fallen back along the move, the move ends at the candidates' reach, not at the chosen point."""
    from fahp.planners import registry
    from fahp.sim.loop import Percept, _task

    w = world_from_dict({"name": "open", "description": "kind=test", "bounds": [0, 0, 20, 20], "obstacles": [],
                         "start": [10, 5, 0.0], "goal": [10, 18]})
    p = registry.build("fahp_safe")
    for shift, end_y in ((-0.2, None), (0.2, "chosen")):
        mind = p.start(_task(w, p, np.array(w.start), np.array(w.goal)))
        pose = np.array(w.start)
        turn = mind.decide(Percept(0, pose, scan(w, pose, w.robot.sensor), 100))
        np.testing.assert_allclose(turn.poses[0], [10.0, 5.0, np.pi / 2])  # turns to face the target first
        chosen = mind.pending[0].copy()
        assert chosen[1] - 5.0 == pytest.approx(mind.reach)
        seen = turn.poses[0] + np.array([0.0, shift, 0.0])
        move = mind.decide(Percept(1, seen, scan(w, seen, w.robot.sensor), 99)).poses[0]
        if end_y == "chosen":  # a shorter move: the chosen point itself
            np.testing.assert_array_equal(move, chosen)
        else:
            np.testing.assert_allclose(move, [10.0, 4.8 + mind.reach, np.pi / 2], atol=1e-12)
