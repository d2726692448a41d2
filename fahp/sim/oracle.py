"""The one door from a planner to the true world: :class:`Oracle`.

A planner is handed the :class:`fahp.sim.shapes.World` never; whatever of the
truth it is allowed, it asks through an :class:`Oracle` that the simulation loop
puts in its :class:`fahp.sim.loop.Task`. Every such question is a method here,
so ``grep -n "oracle\\." fahp/planners`` lists every place a planner reads the
truth. The methods are the simulator's own exact queries (:mod:`fahp.sim.clearance`,
:mod:`fahp.sim.raster`) on the true world.
"""

from __future__ import annotations

import numpy as np

from . import clearance, raster
from .shapes import Obstacle, World

__all__ = ["Oracle"]


class Oracle:
    """The true world, as far as a planner may ask about it.

    Parameters
    ----------
    world : World
        The simulator's world.
    """

    def __init__(self, world: World, people=None):
        self._world = world
        self._people = people

    def walkers(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The people who walk (:mod:`fahp.sim.people`) as they truly are now: centres (n, 2) [m], velocities
        over their last step (n, 2) [m/s] and radii (n,) [m]; empty in a world without them."""
        crowd = self._people
        if crowd is None or len(crowd) == 0:
            return np.zeros((0, 2)), np.zeros((0, 2)), np.zeros(0)
        pos = crowd.positions[-1]
        vel = (pos - crowd.positions[-2]) / crowd.dt if len(crowd.positions) > 1 else np.zeros_like(pos)
        return pos.copy(), vel, crowd.radii.copy()

    @property
    def obstacles(self) -> tuple[Obstacle, ...]:
        """Every obstacle's true shape (people and boxes included)."""
        return self._world.obstacles

    @property
    def obstacle_boxes(self) -> np.ndarray:
        """Every obstacle's bounding box, rows ``[x0, y0, x1, y1]`` [m]."""
        return self._world.obstacle_boxes

    def clearance(self, points) -> np.ndarray:
        """:func:`fahp.sim.clearance.clearance` of points (N, 2) [m] to the true obstacles."""
        return clearance.clearance(self._world, points)

    def segments_clearance(self, P, Q, cap: float | None = None) -> np.ndarray:
        """:func:`fahp.sim.clearance.segments_clearance` of segments P[i] -> Q[i] [m]."""
        return clearance.segments_clearance(self._world, P, Q, cap)

    def segment_clearance(self, p, q) -> float:
        """:func:`fahp.sim.clearance.segment_clearance` of the segment p -> q [m]."""
        return clearance.segment_clearance(self._world, p, q)

    def occupancy_grid(self, resolution: float, pad: int = 0):
        """:func:`fahp.sim.raster.occupancy_grid` of the true world: the full map."""
        return raster.occupancy_grid(self._world, resolution, pad)

    def world_with(self, indices, start=None, radius: float = 1e-9) -> World:
        """The world with only the obstacles ``indices`` (and its walls), a robot of ``radius`` at ``start``
        (x, y) heading 0: a map to plan on (:func:`fahp.planners.shortest.shortest_path`)."""
        w = self._world
        xy = w.start[:2] if start is None else (float(start[0]), float(start[1]))
        robot = type(w.robot)(radius, w.robot.sensor, w.robot.limits)
        return World(f"{w.name}-known", w.bounds, tuple(w.obstacles[i] for i in sorted(indices)),
                     (xy[0], xy[1], 0.0), w.goal, robot, description="known map")
