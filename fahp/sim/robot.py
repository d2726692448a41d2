"""The robot: its body, its laser range finder and its motion limits, passed as one value.

:class:`Robot` carries the body radius [m], the :class:`LRF` (beams, field of
view, range) and the :class:`UnicycleLimits` of a differential drive; every
planner, the simulator and the executor read them from there.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from .. import validate

__all__ = ["LRF", "UnicycleLimits", "Robot"]


@dataclass(frozen=True)
class LRF:
    """A laser range finder: number of beams, field of view and range (Eqs. 11-13).

    Parameters
    ----------
    beams : int
        Number of beams, >= 2. Default 501 (the paper's n = 1..501).
    fov : float
        Field of view [rad], 0 < fov <= 2*pi. Default pi (+-pi/2 about the
        heading). With ``fov = 2*pi`` the first and last beam coincide.
    range : float
        Detection range r_s [m], > 0. Default 2.0 (the paper's sensing boundary).
    angle_min : float or None
        [rad] angle of the first beam relative to the heading; default ``-fov/2`` (a field centred on
        the heading, the paper's). A scanner whose field is not centred (a LaserScan's ``angle_min``)
        gives it here; the beams then run from ``angle_min`` to ``angle_min + fov``.

    Raises
    ------
    ValueError
        If ``beams`` is not an integer >= 2, ``fov`` is outside (0, 2*pi], ``range`` is not finite
        and > 0, or ``angle_min`` is not finite.
    """

    beams: int = 501
    fov: float = np.pi
    range: float = 2.0
    angle_min: float | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "beams", validate.integer(self.beams, "beams", minimum=2))
        fov = validate.finite(self.fov, "fov")
        if not 0 < fov <= 2 * np.pi:
            raise ValueError(f"fov must be in (0, 2*pi], got {fov:g}")
        object.__setattr__(self, "fov", fov)
        object.__setattr__(self, "range", validate.length(self.range, "sensor range"))
        if self.angle_min is not None:
            object.__setattr__(self, "angle_min", validate.finite(self.angle_min, "angle_min"))

    @property
    def resolution(self) -> float:
        """Angle between neighbouring beams [rad], ``fov / (beams - 1)`` (0.36 deg by default)."""
        return self.fov / (self.beams - 1)

    @cached_property
    def relative_angles(self) -> np.ndarray:
        """Beam angles relative to the heading [rad], ``angle_min + resolution * (n - 1)`` (``angle_min``
        ``-fov/2`` by default), shape (beams,)."""
        first = -self.fov / 2 if self.angle_min is None else self.angle_min
        out = first + self.resolution * np.arange(self.beams)
        out.setflags(write=False)
        return out

    def directions(self, heading: float) -> tuple[np.ndarray, np.ndarray]:
        """``cos P_n, sin P_n`` of every beam (Eq. 11) for a heading [rad], from cached tables.

        By the angle-sum identities, so a decision cycle needs no trigonometry
        over the 501 beams.
        """
        ux, uy = self.unit
        c, s = np.cos(heading), np.sin(heading)
        return c * ux - s * uy, s * ux + c * uy

    @cached_property
    def unit(self) -> tuple[np.ndarray, np.ndarray]:
        """Beam unit vectors ``(cos, sin)`` of :attr:`relative_angles`, in the robot frame (read-only); scans
        rotate the world instead of the 501 beams."""
        ux, uy = np.cos(self.relative_angles), np.sin(self.relative_angles)
        ux.setflags(write=False)
        uy.setflags(write=False)
        return ux, uy


@dataclass(frozen=True)
class UnicycleLimits:
    """Velocity and acceleration limits of a differential-drive robot.

    The defaults are typical of a differential-drive indoor AGV such as a
    Pioneer 3-DX class robot (about 0.75 m/s top speed; we use a conservative
    0.5 m/s for an indoor factory floor).  The controller enforces
    ``0 <= v <= v_max``, ``|omega| <= omega_max``, ``|v'| <= a_max`` and
    ``|omega'| <= alpha_max``.

    Parameters
    ----------
    v_max : float, default 0.5
        Maximum forward speed [m/s].
    omega_max : float, default 1.5
        Maximum yaw rate magnitude [rad/s].
    a_max : float, default 0.5
        Maximum linear acceleration magnitude [m/s^2].
    alpha_max : float, default 3.0
        Maximum angular acceleration magnitude [rad/s^2].

    Raises
    ------
    ValueError
        If any limit is not a finite number > 0 (NaN and inf included).
    """

    v_max: float = 0.5
    omega_max: float = 1.5
    a_max: float = 0.5
    alpha_max: float = 3.0

    def __post_init__(self) -> None:
        for name in ("v_max", "omega_max", "a_max", "alpha_max"):
            validate.positive(getattr(self, name), name)


@dataclass(frozen=True)
class Robot:
    """A disc-shaped differential-drive robot with a laser range finder.

    Parameters
    ----------
    radius : float
        Body radius [m]; every path must keep this clearance. Default 0.3.
    sensor : LRF
        Its laser range finder; ``sensor.range`` is r_s (Eqs. 12-13). Default ``LRF()``.
    limits : UnicycleLimits
        Speed and acceleration limits. Default ``UnicycleLimits()``.

    Raises
    ------
    ValueError
        If the radius is not finite and > 0, or the sensor does not see
        beyond the body (``sensor.range <= radius``).
    TypeError
        If ``sensor`` is not an :class:`LRF` or ``limits`` not :class:`UnicycleLimits`.
    """

    radius: float = 0.3
    sensor: LRF = field(default_factory=LRF)
    limits: UnicycleLimits = field(default_factory=UnicycleLimits)

    def __post_init__(self) -> None:
        object.__setattr__(self, "radius", validate.length(self.radius, "robot radius"))
        if not isinstance(self.sensor, LRF):
            raise TypeError(f"robot sensor must be an LRF, got {type(self.sensor).__name__}")
        if not isinstance(self.limits, UnicycleLimits):
            raise TypeError(f"robot limits must be UnicycleLimits, got {type(self.limits).__name__}")
        if self.sensor.range <= self.radius:
            raise ValueError(
                f"robot sensor_range must be > radius, got sensor_range "
                f"{validate.fmt(self.sensor.range)} <= radius {validate.fmt(self.radius)}"
            )

    @property
    def sensor_range(self) -> float:
        """r_s [m], the range of :attr:`sensor`."""
        return self.sensor.range
