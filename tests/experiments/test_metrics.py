import numpy as np
import pytest

from fahp.experiments import metrics
from fahp.sim.io import world_from_dict

WORLD = world_from_dict({"name": "m", "bounds": [0, 0, 10, 10], "obstacles": [{"circle": [5, 5, 1]}],
                         "start": [1, 1, 0], "goal": [9, 9]})


def test_path_length_and_turns_hand_computed():
    square = np.array([[0, 0], [1, 0], [1, 1], [2, 1], [2.5, 1 + np.sqrt(3) / 2]])
    assert metrics.path_length(square) == pytest.approx(4.0)
    np.testing.assert_allclose(np.rad2deg(metrics.heading_changes(square)), [90, 90, 60])
    assert metrics.steep_turns(square, 30, spacing=1.0) == 3  # 1 m pieces: the vertices themselves
    assert metrics.steep_turns(square, 60, spacing=1.0) == 2
    assert metrics.steep_turns(square, 90, spacing=1.0) == 0


def test_a_turn_is_taken_per_piece_of_path_not_per_vertex():
    # A 40 degree corner 1 m into the path: the first 2 m piece ends 1 m after it, so its chord
    # leaves at atan2(sin 40, 1 + cos 40) = 20 degrees and the second at 40: no turn above 30 per 2 m,
    # one between the 1 m pieces (the vertex itself).
    a = np.deg2rad(40.0)
    p = np.array([[0, 0], [1, 0], [1 + 3 * np.cos(a), 3 * np.sin(a)]])
    np.testing.assert_allclose(np.rad2deg(metrics.heading_changes(metrics.resample(p, 2.0))), [20], atol=1e-9)
    assert metrics.steep_turns(p, 30, spacing=2.0) == 0
    assert metrics.steep_turns(p, 30, spacing=1.0) == 1
    assert metrics.steep_turns(p, 15, spacing=2.0) == 1
    # A right angle 1 m in: the chords of (0, 0) -> (1, 1) -> (1, 3) turn 45 and then 45 degrees.
    assert metrics.steep_turns([[0, 0], [1, 0], [1, 3]], 30, spacing=2.0) == 1


def test_path_metrics_counts_per_sensing_range():
    # 1 m pieces would count the corner; path_metrics takes WORLD's 2 m sensing range.
    a = np.deg2rad(40.0)
    p = np.array([[1, 1, 0], [2, 1, 0], [2 + 3 * np.cos(a), 1 + 3 * np.sin(a), 0]])
    assert WORLD.robot.sensor_range == 2.0
    assert metrics.path_metrics(WORLD, p, [1.0], 1.0).steep_turns == 0
    assert metrics.result_dict(WORLD, _result(p))["steep_turns"] == 0


def _result(path):
    from fahp.sim.result import NavigationResult

    return NavigationResult("reached", np.asarray(path, float), np.ones(1), 1.0, "AHP_dist")


def test_repeated_samples_have_no_direction():
    p = np.array([[0, 0], [1, 0], [1, 0], [2, 0]])
    assert metrics.steep_turns(p, 1, spacing=0.5) == 0
    np.testing.assert_array_equal(metrics.heading_changes(p), [0])  # the repeat dropped: two segments, one change


def test_steep_turns_needs_a_spacing():
    with pytest.raises(TypeError, match="spacing"):
        metrics.steep_turns([[0, 0], [1, 0], [2, 1]], 30)
    with pytest.raises(ValueError, match="spacing"):
        metrics.steep_turns([[0, 0], [1, 0], [2, 1]], 30, spacing=0.0)


def test_safety_score_definition():
    assert metrics.safety_score([1.0, 0.5, 0.1], 1.0) == pytest.approx(100 * 1.6 / 3)
    assert np.isnan(metrics.safety_score([], 1.0))


def test_min_clearance_exact():
    # A horizontal line at y = 7 passes 1 m above the circle's top (y = 6).
    assert metrics.min_clearance(WORLD, [[2, 7], [8, 7]]) == pytest.approx(1.0)
    m = metrics.path_metrics(WORLD, [[2, 7, 0], [8, 7, 0]], [1.0], 1.0)
    assert m.distance == pytest.approx(6) and m.decisions == 1 and m.steep_turns == 0


@pytest.mark.parametrize("path, message", [(np.zeros((3, 1)), "shape"), ([[0, 0], [np.nan, 1]], "NaN")])
def test_bad_paths_raise(path, message):
    with pytest.raises(ValueError, match=message):
        metrics.path_length(path)


def test_bad_threshold_raises():
    with pytest.raises(ValueError, match="threshold_deg"):
        metrics.steep_turns([[0, 0], [1, 0], [2, 1]], 200, spacing=1.0)


# A circle far from the walls, for the clearance measures along a path.
DISC = world_from_dict({"name": "disc", "bounds": [0, 0, 20, 20], "obstacles": [{"circle": [10, 10, 1]}],
                        "start": [1, 1, 0], "goal": [19, 19]})


def _mean_distance_to_disc(a, u0, u1, r=1.0):
    """(1 / (u1 - u0)) * integral of sqrt(u^2 + a^2) - r du, in closed form."""
    F = lambda u: (u * np.hypot(u, a) + a * a * np.arcsinh(u / a)) / 2
    return (F(u1) - F(u0)) / (u1 - u0) - r


def test_straight_path_past_one_circle_hand_computed():
    # y = 11.3 passes 1.3 m from the centre: clearance sqrt(u^2 + 1.3^2) - 1, u = x - 10 in [-3, 3].
    path = [[7, 11.3], [13, 11.3]]
    assert metrics.min_clearance(DISC, path) == pytest.approx(0.3)
    assert metrics.mean_clearance(DISC, path) == pytest.approx(_mean_distance_to_disc(1.3, -3, 3), abs=1e-3)
    # Within 0.5 m where sqrt(u^2 + 1.69) < 1.5: |u| < sqrt(0.56), out of 6 m.
    assert metrics.near_fraction(DISC, path) == pytest.approx(2 * np.sqrt(0.56) / 6, abs=1e-3)
    # Wall-free stretch: nowhere near the 20 m walls, so 0.5 m as the threshold sees only the disc.
    assert metrics.near_fraction(DISC, [[7, 13], [13, 13]]) == 0.0


def test_near_fraction_threshold_and_sampling_step():
    path = [[7, 11.3], [13, 11.3]]
    # Threshold 0.3 m exactly at the closest point: the set {c < 0.3} is empty.
    assert metrics.near_fraction(DISC, path, near=0.3) == pytest.approx(0.0, abs=1e-9)
    # Threshold beyond the farthest point (c(±3) = sqrt(10.69) - 1): the whole path.
    assert metrics.near_fraction(DISC, path, near=2.5) == 1.0
    coarse = metrics.mean_clearance(DISC, path, step=1.0)
    assert coarse == pytest.approx(_mean_distance_to_disc(1.3, -3, 3), abs=1.0 / 4)


def test_constant_clearance_along_a_wall_and_a_bend():
    # 0.4 m from the bottom wall, then straight up 0.4 m from the left wall of a free box.
    free = world_from_dict({"name": "free", "bounds": [0, 0, 10, 10], "obstacles": [],
                            "start": [1, 1, 0], "goal": [9, 9]})
    along = [[5, 0.4], [9, 0.4]]
    assert metrics.mean_clearance(free, along) == pytest.approx(0.4)
    assert metrics.near_fraction(free, along) == pytest.approx(1.0)
    # 2 m at 0.4 m from the wall, then 2 m climbing away from it at 45 degrees:
    # the climb is near while y < 0.5, i.e. for 0.1 * sqrt(2) m of its length.
    climb = [[3, 0.4], [5, 0.4], [5 + np.sqrt(2), 0.4 + np.sqrt(2)]]
    assert metrics.near_fraction(free, climb) == pytest.approx((2 + 0.1 * np.sqrt(2)) / 4, abs=1e-9)
    # Mean: 2 m at 0.4, then 0.4 + s / sqrt(2) for s in [0, 2] (mean 0.4 + 1 / sqrt(2)).
    assert metrics.mean_clearance(free, climb) == pytest.approx((2 * 0.4 + 2 * (0.4 + 1 / np.sqrt(2))) / 4, abs=1e-9)


def test_zero_length_path_takes_its_point():
    assert metrics.mean_clearance(DISC, [[10, 11.2]]) == pytest.approx(0.2)
    assert metrics.near_fraction(DISC, [[10, 11.2], [10, 11.2]]) == 1.0
    assert metrics.near_fraction(DISC, [[10, 12]]) == 0.0


def test_clearance_profile_samples_every_vertex_and_no_gap_above_step():
    s, c = metrics.clearance_profile(DISC, [[7, 13], [10, 13], [10, 13], [13, 16]], step=0.05)
    assert s[0] == 0 and s[-1] == pytest.approx(3 + 3 * np.sqrt(2))
    assert np.diff(s).max() <= 0.05 + 1e-12 and np.all(np.diff(s) >= 0)
    assert 3.0 in s.round(12) and c.min() == pytest.approx(2.0)


def test_path_metrics_and_result_dict_carry_the_new_measures():
    m = metrics.path_metrics(DISC, [[7, 11.3, 0], [13, 11.3, 0]], [1.0], 1.0)
    assert m.mean_clearance == pytest.approx(_mean_distance_to_disc(1.3, -3, 3), abs=1e-3)
    assert m.near_fraction == pytest.approx(2 * np.sqrt(0.56) / 6, abs=1e-3)
    assert m.mean_clearance >= m.min_clearance

    class Run:
        status, planner, sm_max = "reached", "X", 1.0
        path, subgoal_safety = np.array([[7, 11.3, 0], [13, 11.3, 0]]), np.array([1.0])

    out = metrics.result_dict(DISC, Run())
    assert out["min_clearance"] == pytest.approx(0.3) and out["near_obstacle_m"] == metrics.NEAR_OBSTACLE_M
    assert out["mean_clearance"] == round(m.mean_clearance, 9) and out["near_fraction"] == round(m.near_fraction, 9)


@pytest.mark.parametrize("call, message", [
    (lambda: metrics.clearance_profile(DISC, [[7, 13], [8, 13]], step=0), "step must be > 0"),
    (lambda: metrics.mean_clearance(DISC, [[7, 13], [8, 13]], step=np.nan), "step must be a finite number, got nan"),
    (lambda: metrics.near_fraction(DISC, [[7, 13], [8, 13]], near=-1), "near must be > 0"),
])
def test_bad_clearance_arguments_raise(call, message):
    with pytest.raises(ValueError, match=message):
        call()
