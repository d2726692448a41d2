"""Seeded, factory-like benchmark worlds in five families (docs/worlds.md).

:func:`generate_world` builds one hall from a seed and a family (``aisles``,
``u_trap``, ``narrow``, ``long_wall``, ``dense``); :func:`default_worlds` the
fixed benchmark set: ``n`` worlds cycled through :data:`KIND_CYCLE` (2 aisles,
1 u_trap, 1 narrow, 1 long_wall in any five consecutive seeds), then ``n // 5``
dense ones. Everything is drawn from ``numpy.random.default_rng(seed)``, so a
seed always gives the same world. Every world is checked: start and goal at
least ``radius + 0.2`` m clear, and a collision-free path for the robot
exists (:func:`fahp.planners.shortest.shortest_path`); a draw that fails is
redrawn from the same generator. The kind and seed are in the description
(``"kind=u_trap seed=17"``) and the name (``"gen-0017-u_trap"``).
"""

from __future__ import annotations

import math
import re

import numpy as np

from .. import validate
from ..planners.shortest import shortest_path
from ..sim.robot import LRF, Robot
from ..sim.shapes import Circle, Obstacle, Rect, World

__all__ = ["KINDS", "KIND_CYCLE", "generate_world", "default_worlds", "world_kind", "named"]

#: The kinds of generated world. ``"dense"`` is not in :data:`KIND_CYCLE`:
#: :func:`default_worlds` adds dense worlds after the cycled ones.
KINDS = ("aisles", "u_trap", "narrow", "long_wall", "dense")

#: Kind of seed ``s`` is ``KIND_CYCLE[s % len(KIND_CYCLE)]``: 40 % aisles, 20 % each hard case.
KIND_CYCLE = ("aisles", "u_trap", "aisles", "narrow", "long_wall")

#: Robot of every generated world.
ROBOT = Robot(radius=0.3, sensor=LRF(range=2.0))

#: Guaranteed clearance of the start and the goal beyond the robot radius [m].
START_GOAL_MARGIN = 0.2

#: People and boxes keep at least this far from the start and goal [m].
_END_KEEP = 1.2

_MAX_ATTEMPTS = 100

#: Gaps of the dense field, in robot diameters: every gap between neighbouring
#: pillars of a row, between a row's end pillars and the side walls, and between
#: two rows is drawn from this range.
DENSE_GAP = (1.1, 2.0)

#: Radius range of the dense field's pillars [m] (one radius per world).
DENSE_PILLAR_RADIUS = (0.1, 0.2)


def world_kind(world: World) -> str:
    """The kind of a generated world, read from its description (``"kind=... seed=..."``)."""
    for token in world.description.split():
        if token.startswith("kind="):
            return token[len("kind="):]
    raise ValueError(f"world {world.name!r} has no kind in its description")


# ---------------------------------------------------------------------------
# Geometry helpers for placement
# ---------------------------------------------------------------------------


def _box_of(ob: Obstacle) -> tuple[float, float, float, float]:
    """Bounding box (x0, y0, x1, y1) of a rect or circle."""
    if isinstance(ob, Circle):
        return ob.x - ob.radius, ob.y - ob.radius, ob.x + ob.radius, ob.y + ob.radius
    return ob.x, ob.y, ob.x + ob.width, ob.y + ob.height


def _boxes_overlap(a, b, margin: float = 0.0) -> bool:
    """Whether boxes a and b come closer than ``margin``."""
    return a[0] - margin < b[2] and b[0] - margin < a[2] and a[1] - margin < b[3] and b[1] - margin < a[3]


def _distance(ob: Obstacle, xy) -> float:
    """Distance from a point to an obstacle (0 inside)."""
    x, y = xy
    if isinstance(ob, Circle):
        return max(0.0, math.hypot(x - ob.x, y - ob.y) - ob.radius)
    dx = max(ob.x - x, 0.0, x - (ob.x + ob.width))
    dy = max(ob.y - y, 0.0, y - (ob.y + ob.height))
    return math.hypot(dx, dy)


def _obstacle_gap(a: Obstacle, b: Obstacle) -> float:
    """Lower bound on the distance between two rect/circle obstacles (exact for box pairs)."""
    if isinstance(a, Circle) and isinstance(b, Circle):
        return math.hypot(a.x - b.x, a.y - b.y) - a.radius - b.radius
    if isinstance(a, Circle):
        a, b = b, a
    if isinstance(b, Circle):
        return _distance(a, (b.x, b.y)) - b.radius
    dx = max(b.x - (a.x + a.width), a.x - (b.x + b.width), 0.0)
    dy = max(b.y - (a.y + a.height), a.y - (b.y + b.height), 0.0)
    return math.hypot(dx, dy)


def _r(v: float) -> float:
    """Round to the centimetre so world files stay short and readable."""
    return round(float(v), 2)


# ---------------------------------------------------------------------------
# Layout pieces
# ---------------------------------------------------------------------------


def _stations(rng: np.random.Generator, width: float, length: float) -> tuple[list[Rect], list[float]]:
    """Station columns along lengthwise aisles; returns the stations and the aisle centres (x)."""
    n_cols = int(rng.choice([2, 3])) if width >= 24 else 2
    margin = rng.uniform(1.0, 2.0)
    col_w = rng.uniform(4.0, 6.5, n_cols)
    free = width - 2 * margin - col_w.sum()
    aisle = free / (n_cols - 1)
    if aisle < 3.0:  # too tight for this hall: shrink the columns to keep 3 m aisles
        col_w *= (width - 2 * margin - 3.0 * (n_cols - 1)) / col_w.sum()
        aisle = 3.0
    xs = margin + np.concatenate([[0.0], np.cumsum(col_w[:-1] + aisle)])
    centres = [float(xs[k] + col_w[k] + aisle / 2) for k in range(n_cols - 1)]
    stations: list[Rect] = []
    y_lo, y_hi = 4.5, length - 4.5
    for k in range(n_cols):
        y = y_lo + rng.uniform(0.0, 1.5)
        while True:
            h = rng.uniform(3.0, 6.0)
            if y + h > y_hi:
                break
            if rng.random() > 0.15:  # now and then a station is missing
                w = col_w[k] * rng.uniform(0.8, 1.0)
                x = xs[k] + rng.uniform(0.0, col_w[k] - w)
                stations.append(Rect(_r(x), _r(y), _r(w), _r(h), kind="station"))
            y += h + rng.uniform(2.0, 4.0)
    return stations, centres


def _u_trap(rng, width, length, start, goal):
    """Three rects forming a cup opening towards the start, on the start-goal line."""
    cup_w, cup_d, t = rng.uniform(3.0, 6.0), rng.uniform(3.0, 5.0), rng.uniform(0.3, 0.5)
    y_mid = length * rng.uniform(0.4, 0.6)
    (sx, sy), (gx, gy) = start, goal
    x_mid = gx + (sx - gx) * (y_mid - gy) / (sy - gy) + rng.uniform(-0.5, 0.5)
    x0 = min(max(x_mid - cup_w / 2, 2.5), width - 2.5 - cup_w)
    y0 = y_mid - cup_d / 2
    parts = [
        Rect(_r(x0), _r(y0), _r(cup_w), _r(t), kind="wall"),  # bottom, facing the goal
        Rect(_r(x0), _r(y0), _r(t), _r(cup_d), kind="wall"),
        Rect(_r(x0 + cup_w - t), _r(y0), _r(t), _r(cup_d), kind="wall"),
    ]
    keep_out = (x0 - 2.0, y0 - 2.0, x0 + cup_w + 2.0, y0 + cup_d + 2.0)
    return parts, keep_out


def _narrow(rng, width, length):
    """A wall across the hall with one passage of 0.8-1.2 m."""
    gap, t = rng.uniform(0.8, 1.2), rng.uniform(0.3, 0.5)
    y = length * rng.uniform(0.35, 0.65)
    xg = rng.uniform(2.0, width - 2.0 - gap)
    parts = [
        Rect(0.0, _r(y), _r(xg), _r(t), kind="wall"),
        Rect(_r(xg + gap), _r(y), _r(width - xg - gap), _r(t), kind="wall"),
    ]
    keep_out = (-1.0, y - 2.0, width + 1.0, y + t + 2.0)
    return parts, keep_out


def _long_wall(rng, width, gx, gy):
    """A wall of 50-75 % of the width 1.0-1.5 m in front of (above) the goal, covering its x."""
    w, t = width * rng.uniform(0.5, 0.75), rng.uniform(0.3, 0.5)
    y = gy + rng.uniform(1.0, 1.5)
    x0 = gx - w * rng.uniform(0.25, 0.75)
    x0 = min(max(x0, 2.5), width - 2.5 - w)  # leave a way round at both ends
    parts = [Rect(_r(x0), _r(y), _r(w), _r(t), kind="wall")]
    keep_out = (x0 - 1.5, gy - 1.0, x0 + w + 1.5, y + t + 1.5)
    return parts, keep_out


def _gaps(rng, n: int, total: float, lo: float, hi: float):
    """``n`` gaps in ``[lo, hi]`` summing to ``total``: uniform draws scaled about ``lo``; None if impossible."""
    for _ in range(20):
        g = rng.uniform(lo, hi, n)
        k = (total - n * lo) / (g - lo).sum()
        g = lo + (g - lo) * k
        if k >= 0 and g.max() <= hi:
            return g
    return None


def _dense_field(rng, width, length, diameter):
    """Rows of pillars across the hall's middle; every row-, wall- and row-to-row gap in DENSE_GAP diameters.

    Returns the pillars, the rows' y (top first), the pillar radius and the field's keep-out box.
    """
    # Positions are rounded to the millimetre; drawing 1 mm inside the range keeps every gap in it.
    lo, hi = DENSE_GAP[0] * diameter, DENSE_GAP[1] * diameter
    rho = _r(rng.uniform(*DENSE_PILLAR_RADIUS))
    y, y_end = length * 0.6, length * 0.4
    rows = []
    while y >= y_end:
        rows.append(round(y, 3))
        y = rows[-1] - 2 * rho - rng.uniform(lo + 1e-3, hi - 1e-3)
    pillars: list[Circle] = []
    for y in rows:
        # n pillars leave n + 1 gaps (the two outer ones to the walls); this n puts the mean gap mid-range.
        n = max(1, int(round((width - (lo + hi) / 2) / (2 * rho + (lo + hi) / 2))))
        g = _gaps(rng, n + 1, width - 2 * rho * n, lo + 1e-3, hi - 1e-3)
        if g is None:
            raise ValueError("no gaps in range for this row")  # generate_world redraws
        xs = np.round(np.cumsum(g[:-1] + 2 * rho) - rho, 3)
        pillars += [Circle(float(x), float(y), float(rho), kind="pillar") for x in xs]
    keep_out = (-1.0, rows[-1] - rho - 1.0, width + 1.0, rows[0] + rho + 1.0)
    return pillars, rows, float(rho), keep_out


def _draw_dense(rng, width, length, name, description) -> World:
    """A dense field of pillars between the start (top) and the goal (bottom), people and boxes elsewhere."""
    pillars, _, _, keep_out = _dense_field(rng, width, length, 2 * ROBOT.radius)
    sx, gx = rng.uniform(3.0, width - 3.0, 2)
    sy, gy = length - rng.uniform(1.5, 2.5), rng.uniform(1.5, 2.5)
    ends = [(sx, sy), (gx, gy)]
    # The keep-out box holds the whole field, so the scattered obstacles need no gap test against pillars.
    people = _scatter(rng, [], width, length, ends, [keep_out], int(rng.integers(2, 6)), _person, 0.3)
    boxes = _scatter(rng, people, width, length, ends, [keep_out], int(rng.integers(2, 6)), _box, 0.3)
    obstacles: list[Obstacle] = pillars + people + boxes
    return World(name=name, bounds=(0.0, 0.0, float(width), float(length)), obstacles=tuple(obstacles),
                 start=(_r(sx), _r(sy), -math.pi / 2), goal=(_r(gx), _r(gy)), robot=ROBOT, description=description)


def _scatter(rng, obstacles, width, length, ends, keep_outs, n, make, min_gap):
    """Place up to ``n`` obstacles from ``make(rng, x, y)`` in free floor space (rejection sampling)."""
    placed: list[Obstacle] = []
    for _ in range(20 * n):
        if len(placed) == n:
            break
        x, y = rng.uniform(0.6, width - 0.6), rng.uniform(0.6, length - 0.6)
        ob = make(rng, x, y)
        box = _box_of(ob)
        if box[0] < 0.1 or box[1] < 0.1 or box[2] > width - 0.1 or box[3] > length - 0.1:
            continue
        if any(_distance(ob, e) < _END_KEEP for e in ends):
            continue
        if any(_boxes_overlap(box, k) for k in keep_outs):
            continue
        if any(_obstacle_gap(ob, other) < min_gap for other in obstacles + placed):
            continue
        placed.append(ob)
    return placed


def _person(rng, x, y):
    return Circle(_r(x), _r(y), _r(rng.uniform(0.25, 0.3)), kind="person")


def _box(rng, x, y):
    if rng.random() < 0.5:
        side = rng.uniform(0.5, 1.0, 2)
        return Rect(_r(x - side[0] / 2), _r(y - side[1] / 2), _r(side[0]), _r(side[1]), kind="box")
    return Circle(_r(x), _r(y), _r(rng.uniform(0.25, 0.5)), kind="box")


def _draw(rng: np.random.Generator, kind: str, width: float, length: float, name: str, description: str) -> World:
    """One draw of a world of the given kind (may fail the reachability check)."""
    stations, aisles = _stations(rng, width, length)
    sx = float(rng.choice(aisles)) + rng.uniform(-0.5, 0.5)
    gx = float(rng.choice(aisles)) + rng.uniform(-0.5, 0.5)
    if kind == "long_wall":  # somewhere along the bottom end, not only in an aisle
        gx = rng.uniform(3.0, width - 3.0)
    sy, gy = length - rng.uniform(1.5, 2.5), rng.uniform(1.5, 2.5)
    special: list[Rect] = []
    keep_outs = []
    if kind == "u_trap":
        special, k = _u_trap(rng, width, length, (sx, sy), (gx, gy))
        keep_outs.append(k)
    elif kind == "narrow":
        special, k = _narrow(rng, width, length)
        keep_outs.append(k)
    elif kind == "long_wall":
        special, k = _long_wall(rng, width, gx, gy)
        keep_outs.append(k)
    stations = [s for s in stations if not any(_boxes_overlap(_box_of(s), k) for k in keep_outs)]
    obstacles: list[Obstacle] = stations + special
    ends = [(sx, sy), (gx, gy)]
    people = _scatter(rng, obstacles, width, length, ends, keep_outs, int(rng.integers(4, 11)), _person, 0.3)
    obstacles += people
    boxes = _scatter(rng, obstacles, width, length, ends, keep_outs, int(rng.integers(4, 11)), _box, 0.3)
    obstacles += boxes
    return World(
        name=name,
        bounds=(0.0, 0.0, float(width), float(length)),
        obstacles=tuple(obstacles),
        start=(_r(sx), _r(sy), -math.pi / 2),
        goal=(_r(gx), _r(gy)),
        robot=ROBOT,
        description=description,
    )


def _valid(world: World) -> bool:
    """Start and goal clear by radius + margin, and a collision-free path exists."""
    need = world.robot.radius + START_GOAL_MARGIN
    for xy in (world.start[:2], world.goal):
        if min([_distance(ob, xy) for ob in world.obstacles] + [_wall_distance(world, xy)]) < need:
            return False
    return shortest_path(world).status == "ok"


def _wall_distance(world: World, xy) -> float:
    xmin, ymin, xmax, ymax = world.bounds
    return min(xy[0] - xmin, xmax - xy[0], xy[1] - ymin, ymax - xy[1])


def generate_world(seed: int, kind: str | None = None, size=(30, 40)) -> World:
    """A reproducible factory-like world.

    Parameters
    ----------
    seed : int
        Seed of :func:`numpy.random.default_rng`, >= 0.
    kind : str or None
        One of :data:`KINDS`; default ``KIND_CYCLE[seed % 5]``.
    size : (float, float)
        Hall ``(width, length)`` [m], at least 16 x 20; the start is at the
        ``y = length`` end, the goal at ``y = 0``. Default (30, 40).

    Returns
    -------
    World
        Named ``"gen-{seed:04d}-{kind}"`` with description
        ``"kind={kind} seed={seed}"``; valid as described in the module
        docstring.

    Raises
    ------
    ValueError
        On a negative or non-integer seed, an unknown kind or a too small hall.
    RuntimeError
        If no valid world was drawn in 100 attempts (not seen in practice).
    """
    seed = validate.integer(seed, "seed", minimum=0)
    if kind is None:
        kind = KIND_CYCLE[seed % len(KIND_CYCLE)]
    if kind not in KINDS:
        raise ValueError(f"unknown kind {kind!r} (expected one of {', '.join(KINDS)})")
    width, length = (float(v) for v in size)
    if not (math.isfinite(width) and math.isfinite(length)) or width < 16 or length < 20:
        raise ValueError(f"size must be at least (16, 20) m, got {tuple(size)!r}")
    rng = np.random.default_rng(seed)
    name = f"gen-{seed:04d}-{kind}"
    description = f"kind={kind} seed={seed}"
    for _ in range(_MAX_ATTEMPTS):
        try:
            if kind == "dense":
                world = _draw_dense(rng, width, length, name, description)
            else:
                world = _draw(rng, kind, width, length, name, description)
        except ValueError:  # start or goal not clear of an obstacle: redraw
            continue
        if _valid(world):
            return world
    raise RuntimeError(f"no valid {kind} world for seed {seed} in {_MAX_ATTEMPTS} attempts")


def named(name: str) -> World:
    """The generated world called ``name`` (``"gen-{seed:04d}-{kind}"``, as :func:`generate_world` names it).

    Raises
    ------
    ValueError
        If ``name`` is not such a name.
    """
    m = re.fullmatch(r"gen-(\d{4,})-([a-z_]+)", name, re.ASCII) if isinstance(name, str) else None
    world = generate_world(int(m[1]), m[2]) if m and m[2] in KINDS else None
    if world is None or world.name != name:  # e.g. a seed written with too many leading zeros
        raise ValueError(f"not the name of a generated world ('gen-SSSS-KIND', KIND one of {', '.join(KINDS)}): {name!r}")
    return world


def default_worlds(n: int = 200, base_seed: int = 0, dense: int | None = None, processes: int = 1) -> list[World]:
    """The fixed benchmark set: ``generate_world(base_seed + i)`` for ``i < n``, then the dense worlds.

    With ``n`` a multiple of 5 the cycled kinds are exactly in the proportions
    of :data:`KIND_CYCLE` (40 % aisles, 20 % each of u_trap, narrow,
    long_wall). The ``dense`` worlds follow as
    ``generate_world(base_seed + n + i, kind="dense")`` for ``i < dense``
    (default ``n // 5``, as many as each hard kind): they are added after the
    cycled worlds, so the first ``n`` worlds do not depend on ``dense``. The
    default set is 200 cycled + 40 dense worlds.

    ``processes`` > 1 draws them in worker processes (:func:`fahp.experiments.parallel.ordered_map`): the same
    worlds, in the same order, and each one's shortest path, which every draw computes to check
    it, is remembered here as it is after a serial draw (:func:`fahp.planners.shortest.remember`).
    """
    from ..planners.shortest import remember
    from .parallel import ordered_map

    n = validate.integer(n, "n", minimum=0)
    dense = n // 5 if dense is None else validate.integer(dense, "dense", minimum=0)
    jobs = [(base_seed + i, None) for i in range(n)] + [(base_seed + n + i, "dense") for i in range(dense)]
    if validate.integer(processes, "processes", minimum=1) == 1:
        return [generate_world(seed, kind) for seed, kind in jobs]

    def draw(job):
        w = generate_world(*job)
        return w, shortest_path(w)

    made = ordered_map(draw, jobs, processes)
    for w, sp in made:
        remember(w, sp)
    return [w for w, _ in made]
