"""Reference paths of the carried object in the ground plane: straight, an arc, or waypoints.

A path is the object's planned motion from its initial pose: a position along a curve at a
constant speed after ``start_time`` (reached through a smooth start of ``start_ramp`` when it is
positive), with the heading tangent to the curve, so that a team turning along it keeps its
formation around the object (§6.4.6: the object's reference is what every robot's footsteps
follow). Every path gives, at time t [s] after the first control period:

* :meth:`~Path.pose`: the planar displacement ``[x, y, ψ]`` from the initial object pose, in
  {W} (x, y [m]) and about z (ψ [rad]);
* :meth:`~Path.velocity`: its time derivative ``[ẋ, ẏ, ψ̇]``;
* :meth:`~Path.describe`: a JSON-able description (kind and parameters) for the results.

The three kinds:

* :class:`StraightPath`: along the initial heading, ψ constant;
* :class:`ArcPath`: a circle of radius R, positive turning left (ψ̇ = v / R);
* :class:`WaypointPath`: through ``(x, y, ψ)`` waypoints given in the initial object frame, each
  pair joined by a cubic Hermite curve whose end tangents point along the waypoints' headings
  (scaled by the chord length), so position and heading are continuous at the joins; the curve
  is followed at constant speed by arc length.

The chapter gives no path model; these are the standard constant-speed parametrisations
(a negative speed runs the curve backwards).

**The start.** With ``start_ramp`` T = 0 (the default) the speed steps from 0 to v at
``start_time``. With T > 0 it rises as v·σ(τ), σ(τ) = 3τ² − 2τ³, τ = (t − start_time)/T ∈ [0, 1]
(a smoothstep: speed and acceleration continuous, the acceleration 0 at both ends, at most
1.5·v/T), so the arc length is v·T·(τ³ − τ⁴/2) during the ramp and v·(t − start_time − T/2)
after it: the ramped path lags the stepped one by v·T/2. Why it exists: the speed step jolts
every hand reference at once, and in the carrying scene that gives a one-period internal-force
transient at ``start_time`` that no residual can reach (docs/design.md, "The path's start").

The team controller (:class:`~coop_envs.controllers.carry.CarryController`) builds its path
with :func:`make_path` from its configuration.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = [
    "PATH_KINDS",
    "ArcPath",
    "Path",
    "PathError",
    "StraightPath",
    "WaypointPath",
    "make_path",
    "parse_waypoints",
]

PATH_KINDS = ("straight", "arc", "waypoints")


class PathError(ValueError):
    """A path's parameters are invalid; the message says what is valid."""


def _check_common(speed: float, start_time: float, start_ramp: float = 0.0) -> None:
    if not (math.isfinite(speed) and abs(speed) <= 0.5):
        raise PathError(f"speed must be a finite number with |v| ≤ 0.5 m/s, got {speed}")
    if not (math.isfinite(start_time) and start_time >= 0.0):
        raise PathError(f"start_time must be a finite number ≥ 0 s, got {start_time}")
    if not (math.isfinite(start_ramp) and 0.0 <= start_ramp <= 10.0):
        raise PathError(
            f"start_ramp must be a finite number of seconds in [0, 10] (0: the speed steps at "
            f"start_time), got {start_ramp}"
        )


@dataclass(frozen=True)
class Path:
    """Base of the paths: constant ``speed`` [m/s] along the curve from ``start_time`` [s],
    reached over ``start_ramp`` [s] (0: a step; module docstring, "The start")."""

    speed: float = 0.1
    start_time: float = 2.0
    start_ramp: float = 0.0

    def __post_init__(self) -> None:
        _check_common(self.speed, self.start_time, self.start_ramp)

    def travel(self, t: float) -> float:
        """Arc length covered at time ``t`` [m]."""
        elapsed = t - self.start_time
        if elapsed <= 0.0:
            return 0.0
        ramp = self.start_ramp
        if elapsed >= ramp:
            return self.speed * (elapsed - 0.5 * ramp)
        tau = elapsed / ramp
        return self.speed * ramp * tau**3 * (1.0 - 0.5 * tau)

    def speed_at(self, t: float) -> float:
        """The speed along the curve at time ``t`` [m/s]: the time derivative of
        :meth:`travel`."""
        elapsed = t - self.start_time
        if elapsed < 0.0:
            return 0.0
        if elapsed >= self.start_ramp:
            return self.speed
        tau = elapsed / self.start_ramp
        return self.speed * tau * tau * (3.0 - 2.0 * tau)

    def moving(self, t: float) -> bool:
        return t >= self.start_time

    def pose(self, t: float) -> np.ndarray:  # pragma: no cover - abstract
        raise NotImplementedError

    def velocity(self, t: float) -> np.ndarray:  # pragma: no cover - abstract
        raise NotImplementedError

    def describe(self) -> dict:  # pragma: no cover - abstract
        raise NotImplementedError


@dataclass(frozen=True)
class StraightPath(Path):
    """Along the object's initial heading (+x of {W} for the carrying scene)."""

    def pose(self, t: float) -> np.ndarray:
        return np.array([self.travel(t), 0.0, 0.0])

    def velocity(self, t: float) -> np.ndarray:
        return np.array([self.speed_at(t), 0.0, 0.0])

    def describe(self) -> dict:
        return {
            "kind": "straight",
            "speed_m_s": self.speed,
            "start_time_s": self.start_time,
            "start_ramp_s": self.start_ramp,
        }


@dataclass(frozen=True)
class ArcPath(Path):
    """A circle of radius ``radius`` [m] tangent to the initial heading; positive turns left."""

    radius: float = 3.0

    def __post_init__(self) -> None:
        super().__post_init__()
        if not (math.isfinite(self.radius) and abs(self.radius) >= 0.5):
            raise PathError(
                f"radius must be a finite number with |R| ≥ 0.5 m (positive turns left), "
                f"got {self.radius}"
            )

    def pose(self, t: float) -> np.ndarray:
        psi = self.travel(t) / self.radius
        return np.array([self.radius * math.sin(psi), self.radius * (1.0 - math.cos(psi)), psi])

    def velocity(self, t: float) -> np.ndarray:
        if not self.moving(t):
            return np.zeros(3)
        psi = self.travel(t) / self.radius
        v = self.speed_at(t)
        return np.array([v * math.cos(psi), v * math.sin(psi), v / self.radius])

    def describe(self) -> dict:
        return {
            "kind": "arc",
            "radius_m": self.radius,
            "speed_m_s": self.speed,
            "start_time_s": self.start_time,
            "start_ramp_s": self.start_ramp,
        }


def parse_waypoints(text: str) -> np.ndarray:
    """``"x,y,ψ;x,y,ψ;…"`` ([m], [m], [rad], in the initial object frame) → (k, 3)."""
    rows = []
    for k, item in enumerate(part for part in text.split(";") if part.strip()):
        fields = item.split(",")
        try:
            values = [float(f) for f in fields]
        except ValueError:
            values = []
        if len(values) != 3 or not all(math.isfinite(v) for v in values):
            raise PathError(
                f"waypoint {k} {item.strip()!r} must be three finite numbers x,y,ψ "
                '(e.g. --waypoints "1,0,0;2,1,1.57")'
            )
        rows.append(values)
    if not rows:
        raise PathError('waypoints must hold at least one "x,y,ψ" entry')
    return np.array(rows)


@dataclass(frozen=True)
class WaypointPath(Path):
    """Through ``waypoints`` (k, 3) ``[x, y, ψ]`` in the initial object frame, starting at the
    initial pose ``[0, 0, 0]`` (module docstring). ``samples`` per segment tabulate the arc
    length (position and heading are then evaluated on the curve itself). After construction,
    ``length`` is the path's arc length and ``waypoint_travel`` the arc length at each
    waypoint [m]; past the last waypoint the object stops there."""

    waypoints: tuple = ()
    samples: int = 400

    def __post_init__(self) -> None:
        super().__post_init__()
        points = np.asarray(self.waypoints, dtype=float)
        if points.ndim != 2 or points.shape[1] != 3 or len(points) == 0:
            raise PathError(f"waypoints must be a (k ≥ 1, 3) array of [x, y, ψ], got {points}")
        if not np.all(np.isfinite(points)):
            raise PathError("waypoints must be finite")
        knots = np.vstack([np.zeros(3), points])
        chords = np.hypot(*np.diff(knots[:, :2], axis=0).T)
        if np.any(chords < 1e-3):
            k = int(np.argmin(chords))
            raise PathError(
                f"waypoint {k} is {chords[k]:.2g} m from the one before it; consecutive "
                "waypoints must be at least 1 mm apart"
            )
        object.__setattr__(self, "_knots", knots)
        object.__setattr__(self, "_chords", chords)
        # arc length table: per segment, s at `samples` + 1 parameter values
        u = np.linspace(0.0, 1.0, self.samples + 1)
        lengths = []
        tables = []
        total = 0.0
        for j in range(len(chords)):
            xy = self._hermite(j, u)[0]
            ds = np.hypot(*np.diff(xy, axis=0).T)
            s = np.concatenate([[0.0], np.cumsum(ds)])
            tables.append(total + s)
            total += s[-1]
            lengths.append(s[-1])
        object.__setattr__(self, "_u", u)
        object.__setattr__(self, "_s_tables", tables)
        object.__setattr__(self, "length", total)  # [m] the whole path
        # [m] arc length at which each waypoint is reached
        object.__setattr__(self, "waypoint_travel", tuple(float(t[-1]) for t in tables))

    def _hermite(self, j: int, u) -> tuple[np.ndarray, np.ndarray]:
        """Segment ``j`` at parameters ``u``: positions (m, 2) and derivatives d/du (m, 2)."""
        u = np.atleast_1d(np.asarray(u, dtype=float))[:, None]
        p0, p1 = self._knots[j, :2], self._knots[j + 1, :2]
        scale = self._chords[j]
        m0 = scale * np.array([math.cos(self._knots[j, 2]), math.sin(self._knots[j, 2])])
        m1 = scale * np.array([math.cos(self._knots[j + 1, 2]), math.sin(self._knots[j + 1, 2])])
        h00, h10 = 2 * u**3 - 3 * u**2 + 1, u**3 - 2 * u**2 + u
        h01, h11 = -2 * u**3 + 3 * u**2, u**3 - u**2
        position = h00 * p0 + h10 * m0 + h01 * p1 + h11 * m1
        d00, d10 = 6 * u**2 - 6 * u, 3 * u**2 - 4 * u + 1
        d01, d11 = -6 * u**2 + 6 * u, 3 * u**2 - 2 * u
        derivative = d00 * p0 + d10 * m0 + d01 * p1 + d11 * m1
        return position, derivative

    def _locate(self, s: float) -> tuple[int, float]:
        """Segment and curve parameter of arc length ``s`` (clamped to the path's end)."""
        s = min(max(s, 0.0), self.length)
        for j, table in enumerate(self._s_tables):
            if s <= table[-1] or j == len(self._s_tables) - 1:
                return j, float(np.interp(s, table, self._u))
        raise AssertionError("unreachable")  # pragma: no cover

    def _heading(self, j: int, u: float, derivative: np.ndarray) -> float:
        """The tangent's heading, unwrapped to stay next to the segment's start heading."""
        psi = math.atan2(derivative[1], derivative[0])
        start = self._knots[j, 2]
        return start + math.remainder(psi - start, 2.0 * math.pi)

    def pose(self, t: float) -> np.ndarray:
        j, u = self._locate(self.travel(t))
        position, derivative = self._hermite(j, u)
        return np.array([*position[0], self._heading(j, u, derivative[0])])

    def velocity(self, t: float) -> np.ndarray:
        s = self.travel(t)
        if not self.moving(t) or s >= self.length:
            return np.zeros(3)
        j, u = self._locate(s)
        _, derivative = self._hermite(j, u)
        tangent = derivative[0] / np.linalg.norm(derivative[0])
        # heading rate: curvature × speed, the curvature from a symmetric difference in s
        h = min(1e-4, 0.5 * self.length)
        ahead, behind = self._locate(s + h), self._locate(max(s - h, 0.0))
        psi_a = self._heading(ahead[0], ahead[1], self._hermite(*ahead)[1][0])
        psi_b = self._heading(behind[0], behind[1], self._hermite(*behind)[1][0])
        rate = math.remainder(psi_a - psi_b, 2.0 * math.pi) / (s + h - max(s - h, 0.0))
        v = self.speed_at(t)
        return np.array([*(v * tangent), v * rate])

    def describe(self) -> dict:
        return {
            "kind": "waypoints",
            "waypoints": np.asarray(self.waypoints, dtype=float).tolist(),
            "length_m": self.length,
            "speed_m_s": self.speed,
            "start_time_s": self.start_time,
            "start_ramp_s": self.start_ramp,
        }


def make_path(
    kind: str,
    speed: float,
    start_time: float,
    radius: float = 3.0,
    waypoints=(),
    start_ramp: float = 0.0,
):
    """The path of ``kind`` (one of :data:`PATH_KINDS`): ``radius`` [m] is the arc's,
    ``waypoints`` ((k, 3) ``[x, y, ψ]`` or the text of :func:`parse_waypoints`) the waypoint
    path's; each is ignored by the other kinds. ``start_ramp`` [s] is the smooth start (module
    docstring, "The start")."""
    if kind == "straight":
        return StraightPath(speed=speed, start_time=start_time, start_ramp=start_ramp)
    if kind == "arc":
        return ArcPath(speed=speed, start_time=start_time, radius=radius, start_ramp=start_ramp)
    if kind == "waypoints":
        if isinstance(waypoints, str):
            waypoints = parse_waypoints(waypoints)
        points = np.asarray(waypoints, dtype=float)
        if points.size == 0:
            raise PathError('path "waypoints" needs waypoints, e.g. "1,0,0;2,1,1.57"')
        return WaypointPath(
            speed=speed,
            start_time=start_time,
            waypoints=tuple(map(tuple, points.tolist())),
            start_ramp=start_ramp,
        )
    raise PathError(f"path must be one of {list(PATH_KINDS)}, got {kind!r}")
