"""One sub-goal decision cycle (Sections 3, 6.1-6.2): the candidates on a sensor's beams, their three
objectives, the AHP choice, and the search over candidate radii.

:func:`evaluate` is the one entry and :class:`Evaluation` the one result: the candidates at a radius on
the beams of any :class:`fahp.sim.robot.LRF` (Eqs. 11-13), O1 and O2 (:func:`objectives`, Eqs. 14 and 16)
and O3 (the rebuilt Eq. 17, or the move's clearance), the alternative weights (Eqs. 6-8) and the argmax of
Eq. 10. :func:`search` tries the radii of :meth:`fahp.planners.subgoal.Planner.radii` in turn. A run
(:mod:`fahp.planners.subgoal`) and a real robot (:mod:`fahp.planners.navigator`) decide through
:func:`search`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property
from typing import TYPE_CHECKING, Callable, ClassVar

import numpy as np

from .. import model, validate
from ..angles import wrap_angle
from ..decision import ahp
from ..decision.safety import FREE_TOL, safety_margin
from ..sim.robot import LRF, Robot

if TYPE_CHECKING:
    from .subgoal import Planner

__all__ = ["Evaluation", "evaluate", "search", "objectives", "candidate_radii"]

#: O1 and O2 are costs, O3 (the safety margin) a benefit.
_BENEFIT = (False, False, True)


@dataclass(frozen=True, eq=False)
class Evaluation:
    """One decision cycle: what it decided from, every candidate's objectives and score, and the choice.

    The one result of a sub-goal decision (:func:`evaluate`, :meth:`fahp.planners.navigator.Navigator.decide`,
    :func:`trace`); what only a figure needs (:attr:`angles`, :attr:`points`, :attr:`safety`,
    :attr:`refused`) is computed when first read.

    Attributes
    ----------
    planner : Planner
        Whose weights and readings decided (:attr:`weights`).
    pose : ndarray (3,)
        The pose estimate it decided from ``(x, y, theta)`` [m, m, rad].
    ranges : ndarray (beams,)
        The scan [m], read at most ``r_s``.
    target : ndarray (2,)
        The point it headed for (the goal, or a route planner's carrot) [m].
    radius : float
        [m] the body's radius (with a laser's mounting offset, :class:`fahp.planners.navigator.Navigator`).
    lrf : LRF
        The sensor whose beams the candidates follow.
    reach, free_at : float
        [m] the candidates' distance and the reading a beam needs to be free for its candidate.
    feasible : ndarray of bool (beams,) or None
        The moves found clear of the sensed points (None: not asked).
    o3 : ndarray (beams,) or None
        O3 of every beam when it is not the safety margin (``FAHP_safe``'s move clearance).
    free : ndarray of bool (beams,)
        Beams reading at least ``free_at``.
    alternatives : ndarray of int (gamma,)
        Beam indices (0-based) that are alternatives.
    objectives : ndarray (gamma, 3)
        O1 distance [m], O2 rotation [rad], O3 safety margin [-] (or clearance [m]).
    w_alter : ndarray (gamma, 3)
        Alternative weights per objective (Eqs. 6-9).
    scores : ndarray (gamma,)
        ``w_alter @ weights`` (Eq. 10).
    choice : int or None
        Chosen beam index (0-based; the paper's alternative number is ``choice + 1``), None if there is
        no alternative.
    valid : ndarray of bool (beams,) or None
        Beams with a valid reading (a LaserScan's, REP 117); None: all.
    """

    planner: Planner
    pose: np.ndarray
    ranges: np.ndarray
    target: np.ndarray
    radius: float
    lrf: LRF
    reach: float
    free_at: float
    feasible: np.ndarray | None
    o3: np.ndarray | None
    free: np.ndarray
    alternatives: np.ndarray
    objectives: np.ndarray
    w_alter: np.ndarray
    scores: np.ndarray
    choice: int | None
    valid: np.ndarray | None = None
    best: int | None = field(default=None, repr=False)  # the choice's row in alternatives

    #: Why a beam's candidate is no alternative (:attr:`refused`).
    REASONS: ClassVar[tuple[str, ...]] = ("", "invalid", "blocked", "swept")

    @property
    def weights(self) -> np.ndarray:
        """The objective weights ``W_obj`` it decided with (Eq. 3 or Eq. 28)."""
        return self.planner.weights

    @property
    def subgoal(self) -> np.ndarray | None:
        """The chosen sub-goal: ``reach`` along the chosen beam, heading along it [m, m, rad]; None if none."""
        if self.choice is None:
            return None
        heading = self.pose[2] + self.lrf.relative_angles[self.choice]
        return np.array([self.pose[0] + self.reach * np.cos(heading), self.pose[1] + self.reach * np.sin(heading),
                         float(wrap_angle(heading))])

    @property
    def choice_safety(self) -> float | None:
        """O3 of the chosen candidate (its safety margin, or the move's clearance), None if none."""
        return None if self.best is None else float(self.objectives[self.best, 2])

    @cached_property
    def angles(self) -> np.ndarray:
        """Absolute beam angles P_n [rad] (Eq. 11)."""
        return self.pose[2] + self.lrf.relative_angles

    @cached_property
    def points(self) -> np.ndarray:
        """Candidates (Eqs. 12-13) at the cycle's reach [m], shape (beams, 2)."""
        c, s = self.lrf.directions(self.pose[2])
        return self.pose[:2] + self.reach * np.column_stack((c, s))

    @cached_property
    def safety(self) -> np.ndarray:
        """O3 of every beam (rebuilt Eq. 17, or the move's clearance), 0 where not free."""
        if self.o3 is None:
            return safety_margin(self.free, self.lrf.resolution, self.reach, self.radius, self.planner.safety)
        return np.where(self.free, self.o3, 0.0)

    @cached_property
    def refused(self) -> np.ndarray:
        """Why each beam's candidate is no alternative, one of :attr:`REASONS` per beam: ``""`` (an
        alternative), ``"invalid"`` (no valid reading), ``"blocked"`` (the beam reads an echo short of
        ``free_at``: the candidate is beyond what it sees free) or ``"swept"`` (the body's move to it passes
        a sensed point)."""
        out = np.full(self.lrf.beams, "swept", dtype=object)
        out[~self.free] = "blocked"
        if self.valid is not None:
            out[~self.valid] = "invalid"
        out[self.alternatives] = ""
        return out

    def ranking(self, k: int = 5) -> np.ndarray:
        """The ``k`` best beam indices (0-based), best first; ties by beam order."""
        order = np.argsort(-self.scores, kind="stable")[:k]
        return self.alternatives[order]

    def table(self):
        """Every beam as a row: angle [deg], reading [m], refusal, O1-O3 and score of the alternatives
        (a pandas DataFrame; NaN where a beam is no alternative)."""
        import pandas as pd

        o = np.full((self.lrf.beams, 3), np.nan)
        score = np.full(self.lrf.beams, np.nan)
        o[self.alternatives], score[self.alternatives] = self.objectives, self.scores
        return pd.DataFrame({"beam": np.arange(self.lrf.beams), "angle_deg": np.degrees(self.angles),
                             "range_m": self.ranges, "refused": self.refused, "o1_m": o[:, 0],
                             "o2_rad": o[:, 1], "o3": o[:, 2], "score": score,
                             "chosen": np.arange(self.lrf.beams) == (-1 if self.choice is None else self.choice)})


def evaluate(planner: Planner, pose, ranges, goal, robot: Robot, reach: float | None = None,
             free_at: float | None = None, feasible=None, o3=None, *, pairwise: bool = False) -> Evaluation:
    """One decision cycle on a scan (Eqs. 6-17, argmax of Eq. 10 with ties to the lowest beam).

    Parameters
    ----------
    planner : Planner
    pose : array_like (3,)
        ``(x, y, theta)`` [m, m, rad].
    ranges : array_like (beams,)
        The scan of ``robot.sensor`` [m].
    goal : array_like (2,)
        Target [m].
    robot : Robot
        Its radius and sensor.
    reach, free_at : float, optional
        [m] the candidates' distance and the reading a beam needs to be free;
        default the planner's first :meth:`Planner.radii`.
    feasible : array_like of bool (beams,), optional
        Extra mask of beams the robot's body can travel along; default all.
    o3 : array_like (beams,), optional
        O3 of every beam when the planner's O3 is not the safety margin (the move clearance).
    pairwise : bool
        Build the explicit gamma x gamma matrices of Eqs. 6-8 instead of their O(gamma) form (the same
        choice; for reference and benchmarks).

    Returns
    -------
    Evaluation

    Raises
    ------
    ValueError
        If the scan does not match the LRF or has non-finite or negative ranges.
    """
    lrf = robot.sensor
    ranges = _check_scan(ranges, lrf)
    first = planner.radii(robot)[0]
    reach = first[0] if reach is None else float(reach)
    free_at = (first[1] - first[0] + reach) if free_at is None else float(free_at)
    feasible = None if feasible is None else np.asarray(feasible, dtype=bool)
    o3 = None if o3 is None else np.asarray(o3, dtype=float)
    return _evaluate(planner, np.asarray(pose, dtype=float), ranges, np.asarray(goal, dtype=float), robot.radius,
                     lrf, reach, free_at, feasible, o3, pairwise=pairwise)


def _evaluate(planner: Planner, pose, ranges, target, radius: float, lrf: LRF, reach: float, free_at: float,
              feasible, o3, valid=None, pairwise: bool = False) -> Evaluation:
    """:func:`evaluate` on checked inputs, everything O(beams), no Python loop over beams: the hot path of
    every decision of a run."""
    free = ranges >= free_at - FREE_TOL
    alt = np.flatnonzero(free if feasible is None else free & feasible)
    if alt.size == 0:
        empty = np.zeros((0, 3))
        return Evaluation(planner, pose, ranges, target, radius, lrf, reach, free_at, feasible, o3, free, alt,
                          empty, empty, np.zeros(0), None, valid)
    o = np.empty((3, alt.size))
    o[0], o[1] = objectives(pose, target, lrf.relative_angles[alt], reach, planner.rotation, planner.o1)
    o[2] = safety_margin(free, lrf.resolution, reach, radius, planner.safety, beams=alt) if o3 is None else o3[alt]
    eps = model.cost_epsilon(radius, reach) if planner.cost == "epsilon" else (0.0, 0.0, 0.0)
    if pairwise:  # the explicit gamma x gamma matrices of Eqs. 6-8, for reference and benchmarks
        w_alter = np.array([ahp.alternative_weights_pairwise(o[j], benefit=b, cost=planner.cost, epsilon=e)
                            for j, (b, e) in enumerate(zip(_BENEFIT, eps))])
    else:  # SM >= SM_min > 0 on every free beam, the costs are finite and >= 0: no validation
        w_alter = ahp.alternative_weights_rows(o, _BENEFIT, cost=planner.cost, epsilon=eps, validate=False)
    best = ahp.decide(w_alter.T, planner.weights, validate=False)  # Eq. 10: ties to the lowest beam
    return Evaluation(planner, pose, ranges, target, radius, lrf, reach, free_at, feasible, o3, free, alt, o.T,
                      w_alter.T, best.scores, int(alt[best.index]), valid, best.index)


def _check_scan(ranges, lrf: LRF) -> np.ndarray:
    r = validate.array(ranges, "ranges")
    if r.shape != (lrf.beams,):
        raise ValueError(f"ranges must have shape ({lrf.beams},) for this LRF, got {r.shape}")
    if r.min() < 0:
        raise ValueError(f"ranges must be >= 0, got min {r.min():g}")
    return r


def search(planner: Planner, pose, ranges, target, robot: Robot, feasible: Callable, o3: Callable | None = None,
           valid=None) -> Evaluation:
    """The sub-goal of one cycle: :func:`evaluate` at each ``(reach, free_at)`` of :meth:`Planner.radii` in
    turn (only the first without the adaptive radius), the first with an alternative winning; the body fits
    on the move to it.

    ``feasible(reach, free_at)`` gives the mask of clear moves at a radius and ``o3(reach)``, when given, O3 of
    every beam in place of the safety margin; ``valid`` masks beams without a valid reading. Returns the
    winning cycle, or the last one tried (``choice`` None: ``blocked``).

    Raises
    ------
    ValueError
        If ``planner.min_radius`` is less than 2 robot radii.
    """
    for reach, free_at in planner.radii(robot):
        mask = feasible(reach, free_at)
        if valid is not None:
            mask = mask & valid
        ev = _evaluate(planner, pose, ranges, target, robot.radius, robot.sensor, reach, free_at, mask,
                       None if o3 is None else o3(reach), valid)
        if ev.choice is not None:
            return ev
    return ev


def objectives(pose, goal, rel, sensor_range: float, rotation: str = model.ROTATION,
               o1_reading: str = "distance") -> tuple[np.ndarray, np.ndarray]:
    """Objectives O1 (Eq. 14, or its excess) and O2 (Eq. 16, two readings) of candidates on the sensing boundary.

    Parameters
    ----------
    pose : array_like (3,)
        Robot pose ``(x_r, y_r, theta_r)`` [m, m, rad].
    goal : array_like (2,)
        Target ``(x_t, y_t)`` [m].
    rel : ndarray (k,)
        Candidate angles relative to the heading, ``P_n - theta_r`` [rad] (Eq. 11).
    sensor_range : float
        ``r_s`` [m]: the candidates lie at this distance (Eqs. 12–13).
    rotation : {"turn", "printed"}
    o1_reading : {"distance", "excess"}
        :data:`O1_READINGS`: the distance itself, or less the least any candidate can have,
        ``max(D - r_s, 0)``.

    Returns
    -------
    o1, o2 : ndarray (k,)
        Distance from each candidate to the target (or its excess) [m] and rotation [rad],
        both costs, ``>= 0``.

    Notes
    -----
    Eq. 14 is evaluated by the law of cosines in the triangle robot,
    candidate, target — ``|t - p_n|^2 = D^2 + r_s^2 - 2 D r_s cos(P_n - phi)``
    with ``D`` and ``phi`` the target's distance and bearing — which needs
    no candidate coordinates and keeps the decision cycle short.
    """
    x, y, th = float(pose[0]), float(pose[1]), float(pose[2])
    dx, dy = float(goal[0]) - x, float(goal[1]) - y
    dist = math.hypot(dx, dy)
    off = rel - (math.atan2(dy, dx) - th)
    o1 = np.sqrt(np.maximum((dist * dist + sensor_range * sensor_range) - (2.0 * dist * sensor_range) * np.cos(off), 0.0))
    if o1_reading == "excess":  # the least |t - p_n| on the circle of radius r_s is max(D - r_s, 0)
        o1 = np.maximum(o1 - max(dist - sensor_range, 0.0), 0.0)
    if rotation == "turn":
        return o1, np.abs(rel)
    p = th + rel
    bearing = np.arctan2(dy - sensor_range * np.sin(p), dx - sensor_range * np.cos(p))
    return o1, np.abs(wrap_angle(bearing - th))


def candidate_radii(sensor_range: float, min_radius: float) -> tuple[float, ...]:
    """The candidate radii of the adaptive search: ``r_s, r_s/2, r_s/4, ...`` while > ``min_radius``, then it.

    Examples
    --------
    >>> candidate_radii(2.0, 0.6)
    (2.0, 1.0, 0.6)
    >>> candidate_radii(2.0, 0.5)
    (2.0, 1.0, 0.5)
    >>> candidate_radii(2.0, 2.5)
    (2.0,)
    """
    out = [float(sensor_range)]
    while out[-1] / 2 > min_radius:
        out.append(out[-1] / 2)
    if min_radius < out[-1]:
        out.append(float(min_radius))
    return tuple(out)
