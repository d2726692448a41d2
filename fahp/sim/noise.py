"""Seeded noise of the sensor, the pose estimate and the wheels: what the planner sees is not the truth.

:class:`Noise` declares one level (the named :data:`LEVELS`: ``none``, ``typical``,
``harsh``, their figures and sources in docs/noise.md); :func:`parse_noise` reads
a level or ``K=V`` overrides. :func:`fahp.sim.loop.run` draws one run's noise
from a :class:`Channel`: the LRF reads the true range plus a per-run bias and
Gaussian scatter, a beam drops out (reads the maximum) at a rate; the planner's
pose is the true pose plus a mean-reverting (Gauss-Markov) error, or, with
``estimator="odometry"``, its dead reckoning of the moves it commanded, corrected
every 0.25 m or 0.2 rad (:data:`UPDATE`) by a localiser on the map or by scan
matching; a commanded move is executed from the true pose with its length and its
turn scaled by ``1 + bias + scatter`` and its heading drifting with the distance
driven; a whole obstacle may vanish from a scan. A planner with a map is also told its
pose in the odometry frame (:meth:`Channel.odometry`), the dead reckoning alone. Separate seeded streams, so one
channel's draws do not depend on another's level. The truth still judges.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace

import numpy as np

from .. import validate

__all__ = ["Noise", "LEVELS", "ESTIMATORS", "UPDATE", "parse_noise", "Channel"]

#: How the planner's pose estimate is made: ``"stationary"``, the truth plus a Gauss-Markov error (a
#: localiser whose error does not depend on the moves); ``"odometry"``, dead reckoning of the commanded
#: moves, corrected at every :data:`UPDATE` by a localiser (a planner that knows a map) or by scan matching.
ESTIMATORS = ("stationary", "odometry")

#: ``(distance [m], turn [rad])`` after which the odometry estimate is corrected: AMCL's defaults
#: ``update_min_d = 0.25``, ``update_min_a = 0.2``.
UPDATE = (0.25, 0.2)


@dataclass(frozen=True)
class Noise:
    """One level of noise (all >= 0; zero everywhere is no noise).

    Parameters
    ----------
    range_sigma : float
        [m] Gaussian scatter of each beam's reading (drawn per beam and scan).
    dropout : float
        Probability that a beam returns no echo (reads the sensing range), in [0, 1).
    range_bias : float
        [m] half-width of the per-run systematic range error, drawn once from U(-b, b).
    pose_sigma, heading_sigma : float
        [m], [rad] stationary scatter of the pose estimate per axis and of its heading.
    pose_tau : float
        [s] correlation time of the estimate's error (first-order Gauss-Markov); 0 redraws it every cycle.
    speed_sigma, turn_sigma : float
        Relative scatter of an executed move's length and turn, drawn per move.
    speed_bias, turn_bias : float
        Half-widths of their per-run relative biases, drawn once from U(-b, b).
    estimator : {"stationary", "odometry"}
        How the pose estimate is made (:data:`ESTIMATORS`). With ``"odometry"``, ``pose_sigma`` and
        ``heading_sigma`` are the localiser's accuracy at each correction and ``pose_tau`` is unused.
    drift : float
        [rad/m] half-width of the per-run heading drift while driving (a wheel-diameter mismatch: 0.5 %
        on a 0.4 m track turns the robot 0.0125 rad per metre), drawn once from U(-d, d).
    match_sigma, match_heading : float
        [m], [rad] the error scan matching adds per correction to the motion since the last one, for a
        planner without a map (``"odometry"`` only): its estimate's error grows as a random walk.
    object_dropout : float
        Probability that a whole obstacle is missing from a scan (a dark or glass object the laser
        does not see), drawn per obstacle and scan, in [0, 1); the beams then read what lies behind it.
    """

    range_sigma: float = 0.0
    dropout: float = 0.0
    range_bias: float = 0.0
    pose_sigma: float = 0.0
    heading_sigma: float = 0.0
    pose_tau: float = 0.0
    speed_sigma: float = 0.0
    turn_sigma: float = 0.0
    speed_bias: float = 0.0
    turn_bias: float = 0.0
    estimator: str = "stationary"
    drift: float = 0.0
    match_sigma: float = 0.0
    match_heading: float = 0.0
    object_dropout: float = 0.0

    def __post_init__(self):
        if self.estimator not in ESTIMATORS:
            raise ValueError(f"estimator must be one of {ESTIMATORS}, got {self.estimator!r}")
        for f in fields(self):
            if f.name != "estimator":
                object.__setattr__(self, f.name, validate.non_negative(getattr(self, f.name), f.name))
        for name in ("dropout", "object_dropout"):
            if getattr(self, name) >= 1.0:
                raise ValueError(f"{name} must be < 1, got {getattr(self, name)!r}")
        if self.drift > 0.1 or self.match_heading > 0.1 or self.match_sigma > 0.1:
            raise ValueError("drift, match_sigma and match_heading must be at most 0.1")
        for name in ("range_sigma", "range_bias", "pose_sigma"):
            if getattr(self, name) > 1.0:
                raise ValueError(f"{name} must be at most 1 m, got {getattr(self, name)!r}")
        for name in ("heading_sigma", "speed_sigma", "turn_sigma", "speed_bias", "turn_bias"):
            if getattr(self, name) > 0.5:
                raise ValueError(f"{name} must be at most 0.5, got {getattr(self, name)!r}")

    @property
    def none(self) -> bool:
        """Whether every figure is zero (the run is the noise-free one, bit for bit, whatever the estimator)."""
        return all(getattr(self, f.name) == 0.0 for f in fields(self) if f.name != "estimator")


#: The named levels (docs/noise.md): ``typical`` from a SICK LMS1xx's typical statistical and systematic
#: range errors, published indoor AMR localisation accuracy, Stage's default odometry error and a 0.5 %
#: wheel-diameter mismatch; ``harsh`` about three times that (dark or shiny targets, feature-poor aisles,
#: slippery floors, worn wheels). Both estimate the pose by odometry corrected every :data:`UPDATE`.
LEVELS = {
    "none": Noise(),
    "typical": Noise(range_sigma=0.012, dropout=0.01, range_bias=0.03, pose_sigma=0.03, heading_sigma=0.02,
                     speed_sigma=0.01, turn_sigma=0.02, speed_bias=0.015, turn_bias=0.025, estimator="odometry",
                     drift=0.0125, match_sigma=0.005, match_heading=0.001, object_dropout=0.01),
    "harsh": Noise(range_sigma=0.036, dropout=0.05, range_bias=0.04, pose_sigma=0.10, heading_sigma=0.06,
                   speed_sigma=0.03, turn_sigma=0.06, speed_bias=0.045, turn_bias=0.075, estimator="odometry",
                   drift=0.0375, match_sigma=0.015, match_heading=0.003, object_dropout=0.03),
}

_FIELDS = tuple(f.name for f in fields(Noise))


def parse_noise(spec) -> Noise:
    """A :class:`Noise` from a level name, ``K=V`` pairs, or a level then overrides (``"typical,dropout=0.05"``).

    Raises
    ------
    ValueError
        For an unknown level or field, a malformed pair or a value out of range.
    """
    if isinstance(spec, Noise):
        return spec
    if not isinstance(spec, str) or not spec.strip():
        raise ValueError(f"noise must be one of {tuple(LEVELS)} or K=V pairs, got {spec!r}")
    parts = [p.strip() for p in spec.split(",")]
    base = Noise()
    if "=" not in parts[0]:
        if parts[0] not in LEVELS:
            raise ValueError(f"unknown noise level {parts[0]!r}; choose from {tuple(LEVELS)} or give K=V pairs")
        base, parts = LEVELS[parts[0]], parts[1:]
    changes = {}
    for p in parts:
        key, sep, value = p.partition("=")
        key = key.strip()
        if not sep or key not in _FIELDS:
            raise ValueError(f"noise: expected K=V with K one of {', '.join(_FIELDS)}, got {p!r}")
        if key == "estimator":
            changes[key] = value.strip()
            continue
        try:
            changes[key] = float(value)
        except ValueError:
            raise ValueError(f"noise: {key} must be a number, got {value.strip()!r}") from None
        if not math.isfinite(changes[key]):
            raise ValueError(f"noise: {key} must be finite, got {value.strip()!r}")
    return replace(base, **changes)


class Channel:
    """One run's noise: seeded streams (LRF, pose, motion, objects) and the per-run biases.

    Parameters
    ----------
    noise : Noise
    seed : int
        The run's noise seed (>= 0); the same seed gives the same run.
    knows_map : bool
        Whether the planner localises on a map (its odometry corrected by a localiser); else by scan
        matching. Used by ``estimator="odometry"`` only.
    """

    def __init__(self, noise: Noise, seed: int, knows_map: bool = False):
        self.noise, self.knows_map = noise, bool(knows_map)
        seed = validate.integer(seed, "noise_seed", minimum=0)
        lrf, pose, motion, bias, objects = (np.random.default_rng(s) for s in np.random.SeedSequence(seed).spawn(5))
        self._lrf, self._pose, self._motion, self._objects = lrf, pose, motion, objects
        u = bias.uniform(-1.0, 1.0, 3)
        self.range_bias = noise.range_bias * u[0]
        self.speed_bias, self.turn_bias = noise.speed_bias * u[1], noise.turn_bias * u[2]
        self.drift = noise.drift * bias.uniform(-1.0, 1.0) if noise.drift else 0.0
        self._sigma = np.array([noise.pose_sigma, noise.pose_sigma, noise.heading_sigma])
        self._error = self._sigma * pose.standard_normal(3)
        self._odom = None  # the odometry estimate (estimator "odometry"), once the run has begun
        self._wheel = None  # the wheels' dead reckoning, never corrected (estimator "odometry", with a map)
        self._fix = None  # (truth, estimate) at the last correction
        self._since = np.zeros(2)  # commanded distance [m] and turn [rad] since the last correction

    def ranges(self, ranges: np.ndarray, sensing_range: float) -> np.ndarray:
        """A noisy reading of the true ``ranges`` [m]: an echo gets the bias and the scatter (clipped to
        [0, range]: one pushed past the range is no echo); a beam without an echo, or one that drops
        out, reads the range."""
        n = self.noise
        noisy = ranges + self.range_bias + n.range_sigma * self._lrf.standard_normal(ranges.shape)
        noisy = np.where(ranges < sensing_range, np.clip(noisy, 0.0, sensing_range), sensing_range)
        noisy[self._lrf.random(ranges.shape) < n.dropout] = sensing_range
        return noisy

    def missing(self, count: int) -> np.ndarray | None:
        """Which of ``count`` obstacles a scan does not see (each with probability ``object_dropout``);
        None, without a draw, when none can vanish."""
        if self.noise.object_dropout == 0.0 or count == 0:
            return None
        return self._objects.random(count) < self.noise.object_dropout

    def estimate(self, pose: np.ndarray, elapsed: float) -> np.ndarray:
        """The planner's estimate of the true ``pose`` after ``elapsed`` [s] more of the run.

        ``"stationary"``: the error relaxes towards a fresh draw with correlation ``exp(-elapsed /
        pose_tau)``. ``"odometry"``: the dead reckoning of the commanded moves (:meth:`execute`), and once
        the robot has driven or turned :data:`UPDATE` since the last correction, a correction: a
        localiser on the map puts the estimate at the truth plus a draw of its accuracy; scan matching
        applies the true motion since the last correction, with its own error, to the estimate then.
        """
        n = self.noise
        if n.estimator == "odometry":
            if self._odom is None:  # a localiser's first fix; without a map the start is the frame's origin
                self._odom = _wrap(pose + self._error) if self.knows_map else pose.astype(float).copy()
                self._fix = (pose.copy(), self._odom.copy())
                if self.knows_map:
                    self._wheel = self._odom.copy()
            elif self._since[0] >= UPDATE[0] or self._since[1] >= UPDATE[1]:
                if self.knows_map:
                    self._odom = _wrap(pose + self._sigma * self._pose.standard_normal(3))
                else:
                    truth, est = self._fix
                    step = _relative(truth, pose) + np.array([n.match_sigma, n.match_sigma, n.match_heading]) * (
                        self._pose.standard_normal(3))
                    self._odom = _compose(est, step)
                self._fix, self._since = (pose.copy(), self._odom.copy()), np.zeros(2)
            return self._odom.copy()
        rho = 0.0 if n.pose_tau == 0.0 else math.exp(-max(elapsed, 0.0) / n.pose_tau)
        self._error = rho * self._error + math.sqrt(1.0 - rho * rho) * self._sigma * self._pose.standard_normal(3)
        return _wrap(pose + self._error)

    def odometry(self) -> np.ndarray | None:
        """The pose in the odometry frame: the wheels' dead reckoning of the commanded moves from the first
        estimate on, never corrected, so it drifts from the map but never jumps (ROS's ``odom`` frame);
        None when there is no separate one (no map: the scan-matched estimate is the planner's odometry;
        the ``"stationary"`` estimator; before the run's first estimate)."""
        return None if self._wheel is None else self._wheel.copy()

    def execute(self, estimate: np.ndarray, pose: np.ndarray, poses: np.ndarray, sweep: np.ndarray | None):
        """Where the robot really goes: the move ``poses`` (k, 3) commanded in the frame of its
        ``estimate``, executed from its true ``pose`` with its length and turn scaled by one draw of
        ``1 + bias + scatter``, and its heading drifting by ``drift`` per metre along it (the path bent
        accordingly); ``sweep`` (m, 2) likewise. Returns ``(poses, sweep)`` in the true frame. The
        odometry estimate takes the commanded move as done."""
        n = self.noise
        gain_d = 1.0 + self.speed_bias + n.speed_sigma * self._motion.standard_normal()
        gain_t = 1.0 + self.turn_bias + n.turn_sigma * self._motion.standard_normal()
        ce, se = math.cos(estimate[2]), math.sin(estimate[2])
        ct, st = math.cos(pose[2]), math.sin(pose[2])

        def local(xy):
            dx, dy = xy[:, 0] - estimate[0], xy[:, 1] - estimate[1]
            return (ce * dx + se * dy) * gain_d, (-se * dx + ce * dy) * gain_d

        def bend(lx, ly, arc):  # a heading drift k per metre turns a point at arc length s by k s / 2
            if self.drift == 0.0:
                return lx, ly
            a = 0.5 * self.drift * arc
            ca, sa = np.cos(a), np.sin(a)
            return ca * lx - sa * ly, sa * lx + ca * ly

        def world(lx, ly):
            return np.column_stack((pose[0] + ct * lx - st * ly, pose[1] + st * lx + ct * ly))

        xy = np.vstack([estimate[None, :2], poses[:, :2]])
        arc = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(xy, axis=0).T))])[1:] * gain_d
        turn = (poses[:, 2] - estimate[2] + math.pi) % (2.0 * math.pi) - math.pi
        heading = pose[2] + gain_t * turn
        if self.drift != 0.0:
            heading = heading + self.drift * arc
        out = np.column_stack((world(*bend(*local(poses[:, :2]), arc)), heading))
        out[:, 2] = (out[:, 2] + math.pi) % (2.0 * math.pi) - math.pi
        moved = None
        if sweep is not None:
            sw = np.asarray(sweep, dtype=float)
            s_arc = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(sw, axis=0).T))]) * gain_d
            moved = world(*bend(*local(sw), s_arc))
        if self.noise.estimator == "odometry" and self._odom is not None:
            self._since += (arc[-1] / gain_d, abs(turn[-1]))
            self._odom = poses[-1].astype(float).copy()
            if self._wheel is not None:
                self._wheel = _compose(self._wheel, _relative(estimate, poses[-1]))
        return out, moved


def _wrap(pose: np.ndarray) -> np.ndarray:
    out = np.array(pose, dtype=float)
    out[2] = (out[2] + math.pi) % (2.0 * math.pi) - math.pi
    return out


def _relative(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Pose ``b`` in the frame of pose ``a``."""
    c, s = math.cos(a[2]), math.sin(a[2])
    dx, dy = b[0] - a[0], b[1] - a[1]
    return np.array([c * dx + s * dy, -s * dx + c * dy, b[2] - a[2]])


def _compose(a: np.ndarray, rel: np.ndarray) -> np.ndarray:
    """Pose ``a`` moved by ``rel`` in its own frame."""
    c, s = math.cos(a[2]), math.sin(a[2])
    return _wrap(np.array([a[0] + c * rel[0] - s * rel[1], a[1] + s * rel[0] + c * rel[1], a[2] + rel[2]]))
