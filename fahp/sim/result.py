"""The one result type of a navigation run, for every planner, the executor and the baselines.

:func:`fahp.sim.loop.run` returns a :class:`NavigationResult` whatever the
planner; the fields a planner has no use for keep their defaults. This module
imports nothing but numpy.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["NavigationResult"]


def _empty() -> np.ndarray:
    return np.zeros(0)


@dataclass(frozen=True, eq=False)
class NavigationResult:
    """A navigation run.

    Attributes
    ----------
    status : str
        ``"reached"``, or why not: ``"missed"`` (the planner's estimate said it had arrived, the true
        position is farther than :func:`fahp.sim.loop.arrival_tolerance`), ``"collision"`` (the judge's: the body
        touched an obstacle, see ``contact``), ``"blocked"``, ``"looping"``
        (sub-goal planners), ``"local_minimum"`` (APF), ``"stalled"`` (DWA),
        ``"stopped"`` (the unicycle's protective stop, before contact),
        ``"timeout"`` (a leg of the unicycle took too long), ``"no_route"``
        (route planners), or ``"max_steps"`` (the budget of cycles spent).
    path : ndarray (N, 3)
        Poses ``(x, y, theta)`` visited, start first [m, m, rad].
    subgoal_safety : ndarray (decisions,)
        Safety margin (rebuilt Eq. 17) of every chosen sub-goal; empty for
        planners that make no sub-goal decisions.
    sm_max : float
        Plateau of the safety margin, to normalise ``subgoal_safety`` (1 if none).
    planner : str
        Planner label.
    t : ndarray (N,) or None
        Sample times [s] of a timed trajectory (unicycle, DWA).
    v, omega : ndarray (N,) or None
        Speed [m/s] and yaw rate [rad/s] at each sample of a timed trajectory
        (the command held since the previous sample; 0 at the start).
    cycle_time, cycle_cpu : ndarray (cycles,)
        Wall-clock and CPU time [s] of each decision (sensing included).
    emergency : int
        Decisions in which the planner found no admissible motion and braked (DWA).
    contact : Contact or None
        Where the body first touched, for a ``"collision"`` (:class:`fahp.sim.judge.Contact`); the path
        ends there.
    steps : int
        Budget cycles the run used (:func:`fahp.sim.loop.run`'s ``max_steps`` counts them).
    recoveries : int
        Moves of the planner's recovery behaviour (a turn of its full look, backing up; 0 without one).
    arrival_error : float or None
        [m] the true distance to the goal when the planner declared arrival (``"reached"`` or
        ``"missed"``); None otherwise.
    clock : ndarray (N,) or None
        [s] when the robot was at each pose of ``path``, for a run among people (:mod:`fahp.sim.people`);
        None otherwise.
    """

    status: str
    path: np.ndarray
    subgoal_safety: np.ndarray = field(default_factory=_empty)
    sm_max: float = 1.0
    planner: str = ""
    t: np.ndarray | None = None
    v: np.ndarray | None = None
    omega: np.ndarray | None = None
    cycle_time: np.ndarray = field(default_factory=_empty, repr=False)
    cycle_cpu: np.ndarray = field(default_factory=_empty, repr=False)
    emergency: int = 0
    contact: tuple | None = None
    steps: int = 0
    recoveries: int = 0
    arrival_error: float | None = None
    clock: np.ndarray | None = None

    @property
    def decisions(self) -> int:
        """Number of sub-goal decisions made."""
        return int(self.subgoal_safety.size)

    @property
    def duration(self) -> float:
        """[s] time from the first to the last sample (NaN for an untimed path)."""
        return float("nan") if self.t is None else float(self.t[-1] - self.t[0])
