"""Point sets and a brute-force distance shared by the DWA and point-memory tests."""

import numpy as np


def wall_points(x, y0=-2.0, y1=2.0, step=0.01):
    """Points every ``step`` m on the vertical wall ``x`` from ``y0`` to ``y1``."""
    y = np.arange(y0, y1 + 1e-12, step)
    return np.column_stack([np.full_like(y, x), y])


def brute_distance(points, xy):
    """Distance from each of ``xy`` to the nearest of ``points`` (inf if there are none), by brute force."""
    points = np.asarray(points, dtype=float).reshape(-1, 2)
    xy = np.asarray(xy, dtype=float).reshape(-1, 2)
    if len(points) == 0:
        return np.full(len(xy), np.inf)
    return np.sqrt(((xy[:, None, :] - points[None]) ** 2).sum(-1)).min(axis=1)
