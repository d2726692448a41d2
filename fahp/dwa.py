"""The Dynamic Window Approach (DWA) as a sensor-based baseline planner.

After Fox, Burgard & Thrun, "The dynamic window approach to collision
avoidance", IEEE Robotics & Automation Magazine 4(1), 1997. Every control
period ``dt`` the robot samples the *dynamic window* of velocities reachable
under the acceleration limits (:func:`dynamic_window`), keeps the
*admissible* ones on which it can still brake to a stop short of the obstacle
points its LRF has seen (:class:`PointMap`), and executes the one maximising
``G(v, w) = sigma(alpha heading + beta dist + gamma vel)``
(:func:`evaluate_window`). It drives the same unicycle, under the same
:class:`fahp.unicycle.UnicycleLimits`, as the AHP-family executor; every
executed arc passes :func:`fahp.world.check_path` (through a
:class:`fahp.world.PathGuard`). A run ends ``"reached"``,
``"stalled"`` or ``"max_time"`` (:func:`simulate_dwa`, :func:`navigate_dwa`).
The weights alpha = 2, beta = 0.2, gamma = 0.2 are ours, not checked against
the paper. Term-by-term reasoning: ``docs/dwa.md``.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from functools import lru_cache
from typing import NamedTuple

import numpy as np

from .compiled import inline, jit
from .geometry import wrap_angle
from .lrf import LRF, scan
from .pointmap import PointMap, window_hits
from .result import NavigationResult
from . import validate
from .unicycle import UnicycleLimits
from .world import PathGuard, World

__all__ = [
    "DWA",
    "Window",
    "DWATrace",
    "dynamic_window",
    "braking_command",
    "window_samples",
    "rollout",
    "scan_points",
    "PointMap",
    "evaluate_window",
    "simulate_dwa",
    "navigate_dwa",
]

#: Sub-steps per control period on which the executed arc is checked.
_CHECK_SUBSTEPS = 4
#: The 3x3 binomial kernel of sigma.
_KERNEL = np.outer([1.0, 2.0, 1.0], [1.0, 2.0, 1.0]) / 16.0


@jit
def _smooth(g, kernel, out):
    """sigma: ``scipy.ndimage.convolve(g, kernel, mode="nearest")`` of a symmetric 3x3 kernel, bit for bit.

    Each output is ndimage's sum, from 0, of the nine products in row-major
    order, the grid's edge values repeated beyond it.
    """
    n_i, n_j = g.shape
    for i in range(n_i):
        for j in range(n_j):
            acc = 0.0
            for a in range(3):
                ii = min(max(i + a - 1, 0), n_i - 1)
                for b in range(3):
                    acc += g[ii, min(max(j + b - 1, 0), n_j - 1)] * kernel[a, b]
            out[i, j] = acc


@jit
def _score(vf, nw, dt, n_h, first, brake_free, v_brake, a_max, bearing, th_end, cap, v_max, weights, smoothing,
           kernel, dist, admissible, heading, clear, vel, g, score):
    """The window's terms, G (``g``, scratch) and the score: the flat index of the best sample, -1 if none
    (:func:`evaluate_window`; ``score`` is then left unset).

    numpy's expressions one sample at a time, in its order: ``dist``, the
    admissibility test, ``heading = 1 - |wrap(bearing - theta_end)| / pi`` (the
    wrap :func:`fahp.geometry.wrap_angle`'s, with numpy's ``mod``), the
    clearance and velocity terms, then G normalised by each term's largest
    admissible value, summed from 0 in the order heading, clearance, velocity;
    sigma by :func:`_smooth`; the first maximum, as ``argmax``.
    """
    k = vf.size
    two_pi = 2.0 * np.pi
    anyone = False
    for i in range(k):
        d = vf[i] * dt * first[i] if first[i] < n_h else np.inf
        dist[i] = d
        ok = brake_free[i] and (vf[i] <= math.sqrt(2.0 * d * a_max) or vf[i] == v_brake)
        admissible[i] = ok
        anyone = anyone or ok
        m = np.fmod(bearing[i] - th_end[i % nw] + np.pi, two_pi)  # np.mod: fmod moved into [0, 2 pi)
        if m < 0.0:  # (np.mod's +0.0 for a zero remainder gives the same |a| as fmod's -0.0)
            m += two_pi
        a = m - np.pi
        if a >= np.pi:
            a = a - two_pi
        heading[i] = 1.0 - abs(a) / np.pi
        clear[i] = min(d, cap)
        vel[i] = vf[i] / v_max
    if not anyone:
        return -1
    for i in range(k):
        g[i] = 0.0
    for term, weight in ((heading, weights[0]), (clear, weights[1]), (vel, weights[2])):
        top = -np.inf
        for i in range(k):
            if admissible[i] and term[i] > top:
                top = term[i]
        if weight > 0 and top > 0:
            for i in range(k):
                g[i] = g[i] + weight * term[i] / top
    for i in range(k):
        if not admissible[i]:
            g[i] = 0.0
    if smoothing:
        _smooth(g.reshape((k // nw, nw)), kernel, score.reshape((k // nw, nw)))
    else:
        score[:] = g
    best = 0
    for i in range(k):
        score[i] = score[i] if admissible[i] else -np.inf
        if score[i] > score[best]:
            best = i
    return best


@dataclass(frozen=True)
class DWA:
    """Parameters of the Dynamic Window Approach (the terms are explained in docs/dwa.md).

    Parameters
    ----------
    limits : UnicycleLimits
        ``v_max`` [m/s], ``omega_max`` [rad/s], ``a_max`` [m/s^2],
        ``alpha_max`` [rad/s^2]; the same limits as the AHP planners' executor.
    dt : float
        Control period [s]; velocities are held over it. Default 0.1.
    horizon : float
        Prediction time [s], ``>= dt``, rounded to a whole number of periods.
        Default 3.0: at ``v_max = 0.5`` m/s the prediction reaches 1.5 m, so
        with the robot's 0.3 m radius it stays inside the 2 m sensor range.
    v_samples, omega_samples : int
        Grid size over the dynamic window, each >= 2 (ends included).
        Default 15 x 21.
    heading, clearance, velocity : float
        Weights alpha, beta, gamma of heading, dist and vel, >= 0 and not all
        0. Default 2.0, 0.2, 0.2 (our choice; see docs/dwa.md).
    clearance_cap : float
        Saturation of the dist term [m], > 0. Default 1.5, the reach of the
        prediction at full speed (``v_max * horizon``). It must exceed the
        distance the robot needs to swerve round an obstacle at speed: with
        1.0 m the default robot already stops in front of a box squarely
        across its path instead of going round it.
    goal_tolerance : float
        Arrival radius [m], > 0. Default 0.1.
    max_time : float
        Time budget [s], >= dt. Default 300.
    margin : float
        Extra clearance [m] demanded of the prediction samples beyond the
        robot radius, ``>= v_max dt / 2`` (the farthest the robot gets from
        a sample between two of them). The rest covers the gaps between the
        sensed points (beam spacing, 1 cm memory cells). Default 0.05.
    stall_time : float
        Window [s], > 0, of the no-progress test. Default 10.
    min_progress : float
        Progress [m], > 0, that must be made within ``stall_time``. Default 0.1.
    smoothing : bool
        Apply sigma (3x3 binomial smoothing of G over the grid). Default True.

    Raises
    ------
    ValueError
        Naming the bad field, if a value is of the wrong type or out of range.
    """

    limits: UnicycleLimits = UnicycleLimits()
    dt: float = 0.1
    horizon: float = 3.0
    v_samples: int = 15
    omega_samples: int = 21
    heading: float = 2.0
    clearance: float = 0.2
    velocity: float = 0.2
    clearance_cap: float = 1.5
    goal_tolerance: float = 0.1
    max_time: float = 300.0
    margin: float = 0.05
    stall_time: float = 10.0
    min_progress: float = 0.1
    smoothing: bool = True

    def __post_init__(self) -> None:
        if not isinstance(self.limits, UnicycleLimits):
            raise ValueError(f"limits must be a UnicycleLimits, got {type(self.limits).__name__}")
        for name in ("dt", "horizon", "clearance_cap", "goal_tolerance", "max_time", "stall_time",
                     "min_progress"):
            object.__setattr__(self, name, validate.positive(getattr(self, name), name))
        for name in ("heading", "clearance", "velocity", "margin"):
            object.__setattr__(self, name, validate.non_negative(getattr(self, name), name))
        if self.heading + self.clearance + self.velocity == 0:
            raise ValueError("heading, clearance and velocity weights must not all be 0")
        if self.horizon < self.dt:
            raise ValueError(f"horizon must be >= dt ({self.dt!r}), got {self.horizon!r}")
        if self.max_time < self.dt:
            raise ValueError(f"max_time must be >= dt ({self.dt!r}), got {self.max_time!r}")
        if self.margin < 0.5 * self.limits.v_max * self.dt:
            raise ValueError(
                f"margin must be >= v_max * dt / 2 = {0.5 * self.limits.v_max * self.dt:g} m "
                f"(the motion between prediction samples), got {self.margin!r}"
            )
        for name in ("v_samples", "omega_samples"):
            object.__setattr__(self, name, validate.integer(getattr(self, name), name, minimum=2))
        object.__setattr__(self, "smoothing", validate.boolean(self.smoothing, "smoothing"))

    @property
    def horizon_steps(self) -> int:
        """Number of ``dt`` steps of the prediction (>= 1)."""
        return max(1, int(round(self.horizon / self.dt)))

    @property
    def brake_steps(self) -> int:
        """Steps of the longest braking manoeuvre, executed step included."""
        lim = self.limits
        n_v = math.ceil(lim.v_max / (lim.a_max * self.dt) - 1e-9)
        n_w = math.ceil(lim.omega_max / (lim.alpha_max * self.dt) - 1e-9)
        return 1 + max(n_v, n_w)


# ---------------------------------------------------------------------------
# Dynamic window and kinematics
# ---------------------------------------------------------------------------


def dynamic_window(v: float, omega: float, limits: UnicycleLimits, dt: float) -> tuple[float, float, float, float]:
    """The velocities reachable within ``dt``, intersected with the velocity limits.

    Parameters
    ----------
    v, omega : float
        Current speed [m/s] (``0 <= v <= v_max``) and yaw rate [rad/s].
    limits : UnicycleLimits
    dt : float
        Control period [s].

    Returns
    -------
    v_lo, v_hi, w_lo, w_hi : float
        ``[max(0, v - a_max dt), min(v_max, v + a_max dt)]`` and
        ``[max(-omega_max, omega - alpha_max dt), min(omega_max, omega + alpha_max dt)]``.
    """
    dv, dw = limits.a_max * dt, limits.alpha_max * dt
    return (max(0.0, v - dv), min(limits.v_max, v + dv),
            max(-limits.omega_max, omega - dw), min(limits.omega_max, omega + dw))


def braking_command(v, omega, limits: UnicycleLimits, dt: float):
    """One step of maximal deceleration: ``v`` down by ``a_max dt`` (not below 0), ``omega`` towards 0.

    Broadcasts over array inputs.
    """
    v_b = np.maximum(0.0, np.asarray(v, dtype=float) - limits.a_max * dt)
    w = np.asarray(omega, dtype=float)
    w_b = np.sign(w) * np.maximum(0.0, np.abs(w) - limits.alpha_max * dt)
    if v_b.ndim == 0:
        return float(v_b), float(w_b)
    return v_b, w_b


def window_samples(dwa: DWA, v: float, omega: float) -> tuple[np.ndarray, np.ndarray]:
    """Sample grid of the dynamic window: ``(vs, ws)`` of sizes ``v_samples`` and ``omega_samples``.

    Evenly spaced with both ends included; the sample of ``ws`` nearest the
    braking yaw rate (:func:`braking_command`) is replaced by it, so the
    braking command ``(vs[0], w_brake)`` is always on the grid (``vs[0]`` is
    already the braking speed). Both arrays are increasing.
    """
    v_lo, v_hi, w_lo, w_hi = dynamic_window(v, omega, dwa.limits, dwa.dt)
    vs = np.linspace(v_lo, v_hi, dwa.v_samples)
    ws = np.linspace(w_lo, w_hi, dwa.omega_samples)
    _, w_brake = braking_command(v, omega, dwa.limits, dwa.dt)
    ws[np.argmin(np.abs(ws - w_brake))] = w_brake
    return vs, ws


def _sinc(x: np.ndarray) -> np.ndarray:
    """sin(x) / x, 1 at 0 (no cancellation for small x)."""
    x = np.asarray(x, dtype=float)
    return np.divide(np.sin(x), x, out=np.ones_like(x), where=x != 0)


def _held(pose: np.ndarray, v: np.ndarray, omega: np.ndarray, n: int, dt: float) -> np.ndarray:
    """:func:`rollout` of commands held constant for n steps, in closed form, shape (K, n + 1, 3).

    After time t the robot is at chord ``v t sinc(omega t / 2)`` in direction
    ``theta + omega t / 2``.
    """
    pose = np.asarray(pose, dtype=float)
    t = np.arange(n + 1) * dt
    half = np.multiply.outer(np.asarray(omega, dtype=float), 0.5 * t)
    s = np.multiply.outer(np.asarray(v, dtype=float), t) * _sinc(half)
    ang = pose[2] + half
    return np.stack([pose[0] + s * np.cos(ang), pose[1] + s * np.sin(ang), pose[2] + 2.0 * half], axis=-1)


def rollout(pose, v, omega, dt: float) -> np.ndarray:
    """Integrate the unicycle exactly under piecewise-constant commands.

    Each step holds ``(v, omega)`` for ``dt``: the robot moves along the arc
    of chord ``v dt sinc(omega dt / 2)`` in direction ``theta + omega dt / 2``
    and turns by ``omega dt`` (exact; a straight line when ``omega = 0``).

    Parameters
    ----------
    pose : array_like (3,)
        Start ``(x, y, theta)`` [m, m, rad].
    v, omega : array_like (K, n)
        Commands of K trajectories over n steps.
    dt : float

    Returns
    -------
    ndarray (K, n + 1, 3)
        Poses, the start first; theta is continuous (not wrapped).
    """
    pose = np.asarray(pose, dtype=float)
    v = np.atleast_2d(np.asarray(v, dtype=float))
    dth = np.atleast_2d(np.asarray(omega, dtype=float)) * dt
    v, dth = np.broadcast_arrays(v, dth)
    k = v.shape[0]
    zero = np.zeros((k, 1))
    th = pose[2] + np.concatenate([zero, np.cumsum(dth, axis=1)], axis=1)
    chord = v * dt * _sinc(0.5 * dth)
    mid = th[:, :-1] + 0.5 * dth
    x = pose[0] + np.concatenate([zero, np.cumsum(chord * np.cos(mid), axis=1)], axis=1)
    y = pose[1] + np.concatenate([zero, np.cumsum(chord * np.sin(mid), axis=1)], axis=1)
    return np.stack([x, y, th], axis=-1)


def scan_points(world: World, pose, lrf: LRF = LRF()) -> np.ndarray:
    """World-frame points where the LRF beams hit something within ``world.robot.sensor_range``.

    Returns
    -------
    ndarray (M, 2)
        One point per beam whose reading is shorter than the range [m].
    """
    r_s = world.robot.sensor_range
    ranges = scan(world, pose, lrf, r_s)
    hit = ranges < r_s * (1.0 - 1e-12)
    ang = pose[2] + lrf.relative_angles[hit]
    r = ranges[hit]
    return np.column_stack([pose[0] + r * np.cos(ang), pose[1] + r * np.sin(ang)])


class _Geometry(NamedTuple):
    """What a decision needs that depends on the current velocity only (see :func:`_window_geometry`)."""

    vs: np.ndarray
    ws: np.ndarray
    vf: np.ndarray
    wf: np.ndarray
    command: tuple[float, float]
    half: np.ndarray  # (nw, n_h): omega t / 2 at the held samples 1..n_h, per omega of ws
    t: np.ndarray  # (n_h,): their times
    sinc: np.ndarray  # (nw, n_h): sinc(omega t / 2) at them; the chord is v t sinc
    reach: float  # arc length beyond which held samples are not asked about
    brake_th: np.ndarray  # (nw, nb + 1): heading change along the braking manoeuvre, per omega
    brake_half: np.ndarray  # (nw, nb): half the heading change of each braking step, per omega
    brake_dv: np.ndarray  # (nb,): speed lost before each braking step
    brake_sinc: np.ndarray  # (nw, nb): sinc of each braking step's half turn, per omega


@inline
def _sinc1(x):
    """:func:`_sinc` of one number, in compiled loops."""
    return np.sin(x) / x if x != 0 else 1.0


@jit
def _omega_tables(ws, t, alpha_max, dt, half, sinc, brake_th, brake_half, brake_sinc):
    """The per-yaw-rate tables of :func:`_window_geometry`, numpy's expressions element by element.

    ``half[j, s - 1] = ws[j] (0.5 t[s])`` and its :func:`_sinc` for the samples s = 1..n_h
    (``numpy.multiply.outer(ws, 0.5 t)``); per braking step k the yaw rate
    ``sign(w) max(0, |w| - (k alpha_max) dt)`` times dt, summed from 0 into ``brake_th``
    (``numpy.cumsum``'s order), its half (``brake_half``) and that half's sinc. numba's ``np.sin``
    calls the libm numpy's float64 loop calls (a test compares them on this machine).
    """
    nb = brake_half.shape[1]
    for j in range(ws.shape[0]):
        w = ws[j]
        for s in range(1, t.shape[0]):
            x = w * (0.5 * t[s])
            half[j, s - 1] = x
            sinc[j, s - 1] = _sinc1(x)
        sign = 1.0 if w > 0 else (-1.0 if w < 0 else 0.0)  # np.sign: 0.0 for either zero
        brake_th[j, 0] = 0.0
        turned = 0.0
        for k in range(nb):
            rest = abs(w) - k * alpha_max * dt
            d = sign * (rest if rest > 0.0 else 0.0) * dt  # np.maximum(0.0, rest): |w| is never -0.0
            turned = d if k == 0 else turned + d
            brake_th[j, k + 1] = turned
            h = 0.5 * d
            brake_half[j, k] = h
            brake_sinc[j, k] = _sinc1(h)


@lru_cache(maxsize=16)
def _window_geometry(dwa: DWA, v0: float, w0: float, sign_v: float, sign_w: float) -> _Geometry:
    """The velocity-only part of :func:`evaluate_window`, cached (the robot often keeps its velocity).

    The same expressions as :func:`window_samples`, :func:`_held` and
    :func:`rollout` (the per-yaw-rate ones in :func:`_omega_tables`),
    evaluated once per current velocity; the pose-dependent rest is done per
    decision, so every number is the one those functions give. ``sign_v``,
    ``sign_w`` keep +0.0 and -0.0 apart in the cache key.
    """
    lim, dt = dwa.limits, dwa.dt
    vs, ws = window_samples(dwa, v0, w0)
    nv, nw = vs.size, ws.size
    vf, wf = np.repeat(vs, nw), np.tile(ws, nv)  # the grid (vs[k // nw], ws[k % nw]), flattened
    n_h, nb = dwa.horizon_steps, dwa.brake_steps
    t = np.arange(n_h + 1) * dt
    # What depends on omega alone is kept per omega; :func:`fahp.pointmap.window_hits` forms the products with
    # the speeds (v t times sinc, as rollout and _held multiply them).
    half, sinc = np.empty((nw, n_h)), np.empty((nw, n_h))
    brake_th, brake_half, brake_sinc = np.empty((nw, nb + 1)), np.empty((nw, nb)), np.empty((nw, nb))
    _omega_tables(ws, t, lim.alpha_max, dt, half, sinc, brake_th, brake_half, brake_sinc)
    geometry = _Geometry(vs, ws, vf, wf, braking_command(v0, w0, lim, dt), half, t[1:], sinc,
                         max(dwa.clearance_cap, lim.v_max**2 / (2.0 * lim.a_max)), brake_th, brake_half,
                         np.arange(nb) * lim.a_max * dt, brake_sinc)
    for a in geometry:
        if isinstance(a, np.ndarray):
            a.setflags(write=False)
    return geometry


# ---------------------------------------------------------------------------
# One decision
# ---------------------------------------------------------------------------


class Window(NamedTuple):
    """One DWA decision, every intermediate kept (arrays are ``(v_samples, omega_samples)``).

    Attributes
    ----------
    v, omega : ndarray (nv,), (nw,)
        Sample grid [m/s], [rad/s] (:func:`window_samples`).
    dist : ndarray
        Arc length to the first obstacle on the held trajectory [m] (inf if none).
    brake_free : ndarray of bool
        Whether the braking manoeuvre stays clear.
    admissible : ndarray of bool
        ``brake_free & (v <= sqrt(2 dist a_max))`` (the second condition
        waived on the maximal-deceleration row ``v == v[0]``).
    heading, clearance, velocity : ndarray
        The raw terms: ``1 - |theta|/pi``, ``min(dist, cap)`` [m], ``v / v_max``.
    score : ndarray
        G after normalisation, weighting and sigma; ``-inf`` where inadmissible.
    choice : tuple of int or None
        Grid index ``(i, j)`` of the chosen sample; None if nothing is admissible.
    command : tuple of float
        ``(v, omega)`` to execute: the chosen sample, or the braking command.
    """

    v: np.ndarray
    omega: np.ndarray
    dist: np.ndarray
    brake_free: np.ndarray
    admissible: np.ndarray
    heading: np.ndarray
    clearance: np.ndarray
    velocity: np.ndarray
    score: np.ndarray
    choice: tuple[int, int] | None
    command: tuple[float, float]


def evaluate_window(dwa: DWA, pose, velocity, goal, points, radius: float) -> Window:
    """Compute the dynamic window at ``pose`` and choose a velocity.

    Parameters
    ----------
    dwa : DWA
    pose : array_like (3,)
        ``(x, y, theta)`` [m, m, rad].
    velocity : (float, float)
        Current ``(v, omega)`` [m/s, rad/s], finite, ``v >= 0`` (the robot does not reverse).
    goal : array_like (2,)
        [m]
    points : array_like (M, 2) or PointMap
        Obstacle points in the world frame [m] (M may be 0); a
        :class:`PointMap` gives the same answer faster.
    radius : float
        Robot radius [m]; predictions must keep ``radius + margin`` from the points.

    Returns
    -------
    Window
    """
    pose = np.asarray(pose, dtype=float)
    goal = np.asarray(goal, dtype=float)
    v0, w0 = float(velocity[0]), float(velocity[1])
    if not (v0 >= 0 and math.isfinite(v0) and math.isfinite(w0)):
        raise ValueError(f"velocity must be (v >= 0, omega), both finite, got ({v0!r}, {w0!r})")
    lim, dt = dwa.limits, dwa.dt
    geo = _window_geometry(dwa, v0, w0, math.copysign(1.0, v0), math.copysign(1.0, w0))
    vs, ws, vf, wf = geo.vs.copy(), geo.ws.copy(), geo.vf, geo.wf
    nv, nw = vs.size, ws.size

    # Held trajectories over the horizon (samples 1..n_h, the closed form of
    # _held), and braking manoeuvres (rollout). Samples of the held
    # trajectories beyond arc length `reach` cannot change the decision: the
    # dist term saturates at clearance_cap, and admissibility needs
    # dist >= v^2 / (2 a_max) only; those are not asked about.
    # The angles depend on omega alone: window_hits takes their cos and sin once per omega.

    required = radius + dwa.margin
    pmap = points if isinstance(points, PointMap) else PointMap.from_points(points)
    # The robot's own clearance d0, exact up to the farthest any sample gets from the robot (then
    # that distance): every sample within d0 - required of the robot is free (1-Lipschitz).
    bound = geo.reach + lim.v_max * dt + required
    d0 = min(float(pmap.distance(pose[None, :2], bound)[0]), bound)
    if d0 < required:
        # A newly seen point is already within the margin: demand only that
        # the robot gets no closer to the points than it is now.
        required = d0
    # Each trajectory's first blocked sample (exact; the Lipschitz ball and then the grid settle
    # most samples). Column j of `first` is sample j + 1.
    k = vf.size
    first, brake_free = np.empty(k, dtype=np.int64), np.empty(k, dtype=bool)
    x_end, y_end = np.empty(k), np.empty(k)
    if not window_hits(float(pose[0]), float(pose[1]), float(pose[2]), vf, dt, geo.t, geo.sinc, geo.half, geo.reach,
                        geo.brake_dv, geo.brake_sinc, geo.brake_th, geo.brake_half, (d0 - required) ** 2, required,
                        *pmap.kernel_args(required), first, brake_free, x_end, y_end):
        raise ValueError("the pose must be finite")
    bearing = np.arctan2(goal[1] - y_end, goal[0] - x_end)  # numpy's arctan2; the rest in _score
    dist, heading, clear, vel, g, score = (np.empty(k) for _ in range(6))
    admissible = np.empty(k, dtype=bool)
    best = _score(vf, nw, dt, geo.t.size, first, brake_free, vs[0], lim.a_max, bearing, pose[2] + geo.brake_th[:, -1],
                  dwa.clearance_cap, lim.v_max, (dwa.heading, dwa.clearance, dwa.velocity), dwa.smoothing, _KERNEL,
                  dist, admissible, heading, clear, vel, g, score)
    if best < 0:
        choice, command = None, geo.command
        score = np.full(k, -np.inf)
    else:
        choice, command = (best // nw, best % nw), (float(vf[best]), float(wf[best]))

    shape = (nv, nw)
    return Window(v=vs, omega=ws, dist=dist.reshape(shape), brake_free=brake_free.reshape(shape),
                  admissible=admissible.reshape(shape), heading=heading.reshape(shape),
                  clearance=clear.reshape(shape), velocity=vel.reshape(shape),
                  score=score.reshape(shape), choice=choice, command=command)


# ---------------------------------------------------------------------------
# Navigation loop
# ---------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class DWATrace(NavigationResult):
    """A DWA run: a :class:`fahp.result.NavigationResult` with the DWA's timings.

    ``status`` is ``"reached"``, ``"stalled"`` or ``"max_time"``; ``path``
    holds the executed poses every ``dt``, start first, theta wrapped to
    [-pi, pi); ``t`` their times; ``v``, ``omega`` (N - 1,) the command held
    over each step [m/s, rad/s]. No sub-goal decisions: ``subgoal_safety`` is
    empty, ``sm_max`` 1, ``planner`` ``"DWA"``.

    Attributes
    ----------
    cycle_time : ndarray (N - 1,)
        Wall-clock time of each decision (scan, memory, window) [s].
    cycle_cpu : ndarray (N - 1,)
        CPU time of the same [s] (less sensitive to a busy machine).
    emergency : int
        Cycles in which nothing was admissible and the braking command was executed.
    dt : float
        Control period [s].
    """

    cycle_time: np.ndarray = field(default_factory=lambda: np.zeros(0))
    cycle_cpu: np.ndarray = field(default_factory=lambda: np.zeros(0))
    emergency: int = 0
    dt: float = 0.0

    @property
    def time(self) -> float:
        """Simulated duration of the run [s] (:attr:`duration`: ``t`` is ``dt`` times the step)."""
        return self.duration


@jit
def _arc(x0, y0, th0, v, w, dt, n, out):
    """:func:`_executed_arc` into ``out`` (n + 1, 3): rollout's operations on scalars, in its order."""
    h = dt / n
    dth = w * h
    half = 0.5 * dth
    chord = v * h * _sinc1(half)  # v dt times _sinc(dth / 2)
    out[0, 0] = x0 + 0.0
    out[0, 1] = y0 + 0.0
    out[0, 2] = th0 + 0.0
    turned = 0.0
    sx = 0.0
    sy = 0.0
    for i in range(n):
        mid = (th0 + turned) + half
        tx = chord * np.cos(mid)
        ty = chord * np.sin(mid)
        sx = tx if i == 0 else sx + tx
        sy = ty if i == 0 else sy + ty
        turned = dth if i == 0 else turned + dth
        out[i + 1, 0] = x0 + sx
        out[i + 1, 1] = y0 + sy
        out[i + 1, 2] = th0 + turned


def _executed_arc(pose: np.ndarray, v: float, w: float, dt: float) -> np.ndarray:
    """The arc of one step, sampled at ``_CHECK_SUBSTEPS`` sub-steps (exact), shape (n + 1, 3).

    :func:`rollout` of ``(v, w)`` held over the n sub-steps, its operations on scalars in one
    compiled loop (:func:`_arc`): the running sums in order, numba's sin and cos being numpy's.
    """
    out = np.empty((_CHECK_SUBSTEPS + 1, 3))
    _arc(float(pose[0]), float(pose[1]), float(pose[2]), float(v), float(w), float(dt), _CHECK_SUBSTEPS, out)
    return out


def simulate_dwa(world: World, dwa: DWA = DWA(), lrf: LRF = LRF(), *, sense=None, progress=None,
                 planner: str = "DWA") -> DWATrace:
    """Run the DWA from ``world.start`` (at rest) to ``world.goal``.

    Parameters
    ----------
    world : World
    dwa : DWA
    lrf : LRF
        Sensor geometry (default: the paper's 501 beams over 180 degrees).
    sense : callable, optional
        ``sense(pose) -> (points (M, 2), target (2,))``: the scan's hit points
        added to the memory and the point the window is scored towards; default
        :func:`scan_points` and the goal. :func:`fahp.route.navigate_dwa_route`
        passes the carrot on its route.
    progress : callable, optional
        ``progress(pose) -> (remaining [m], restart)`` after each step, for the
        no-progress test (``restart`` forgets the best so far); default the
        distance to the goal, with the start's as the first best.
    planner : str
        The trace's ``planner`` label.

    Returns
    -------
    DWATrace
        A goal farther than ``v_max * max_time + goal_tolerance`` cannot be
        reached within the budget: the run ends at once with ``"max_time"``
        and the start as its path (docs/dwa.md).

    Raises
    ------
    CollisionError
        If an executed step comes closer than ``world.robot.radius`` to an
        obstacle (a bug).
    TypeError
        If ``dwa`` is not a :class:`DWA` or ``lrf`` not an :class:`LRF`.
    """
    if not isinstance(dwa, DWA):
        raise TypeError(f"dwa must be a DWA, got {type(dwa).__name__}")
    if not isinstance(lrf, LRF):
        raise TypeError(f"lrf must be an LRF, got {type(lrf).__name__}")
    radius = world.robot.radius
    goal = np.asarray(world.goal, dtype=float)
    pose = np.asarray(world.start, dtype=float)
    pose[2] = wrap_angle(pose[2])
    dt = dwa.dt
    memory = PointMap(world.bounds, radius + dwa.margin)
    guard = PathGuard(world, radius)
    v, w = 0.0, 0.0
    path, vs, ws, times, cpus = [pose.copy()], [], [], [], []
    emergency = 0
    d_goal = float(np.hypot(*(goal - pose[:2])))
    best, t_best = (d_goal if progress is None else math.inf), 0.0
    n_max = int(math.ceil(dwa.max_time / dt - 1e-9))
    status = "max_time"
    if d_goal <= dwa.goal_tolerance:
        status, n_max = "reached", 0
    elif d_goal - dwa.goal_tolerance > dwa.limits.v_max * dwa.max_time:
        n_max = 0  # out of reach within max_time even straight at v_max: "max_time" without a cycle
    for step in range(n_max):
        tic, cpu = time.perf_counter(), time.process_time()
        points, target = (scan_points(world, pose, lrf), goal) if sense is None else sense(pose)
        memory.add(points)
        win = evaluate_window(dwa, pose, (v, w), target, memory, radius)
        times.append(time.perf_counter() - tic)
        cpus.append(time.process_time() - cpu)
        emergency += win.choice is None
        v, w = win.command
        arc = _executed_arc(pose, v, w, dt)
        guard.check(arc[:, :2])
        pose = arc[-1].copy()
        pose[2] = wrap_angle(pose[2])
        path.append(pose)
        vs.append(v)
        ws.append(w)
        t = (step + 1) * dt
        d_goal = float(np.hypot(*(goal - pose[:2])))
        if d_goal <= dwa.goal_tolerance:
            status = "reached"
            break
        remaining, restart = (d_goal, False) if progress is None else progress(pose)
        if restart:
            best, t_best = math.inf, t
        if remaining <= best - dwa.min_progress:
            best, t_best = remaining, t
        elif t - t_best >= dwa.stall_time - 1e-9:
            status = "stalled"
            break
    return DWATrace(status, np.array(path), planner=planner, t=dt * np.arange(len(path)), v=np.array(vs),
                    omega=np.array(ws), cycle_time=np.array(times), cycle_cpu=np.array(cpus),
                    emergency=emergency, dt=dt)


def navigate_dwa(world: World, dwa: DWA = DWA(), lrf: LRF = LRF()) -> DWATrace:
    """Run the DWA like the other planners: :func:`simulate_dwa`, whose :class:`DWATrace` is a NavigationResult."""
    return simulate_dwa(world, dwa, lrf)
