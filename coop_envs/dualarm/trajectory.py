"""The object motion of Fig. 6.33: grasp, lift a little, shake in x, y, z, rotate about x, y, z.

Phases (times from the reset, [s]):

1. ``[0, t_grasp)``: the palms squeeze the box resting on its support (the reference is still);
2. ``[t_grasp, t_lift)``: a quintic (minimum-jerk) lift by ``lift`` [m];
3. ``[t_lift, t_shake)``: hold; the support is lowered at ``t_lift`` and the reduced model
   estimates the mass from the wrist F/T here;
4. six shakes, each ``shake_duration`` long and ``pause`` apart: translations
   ``d(τ) = A s(τ) sin(2π f τ)`` along x, y, z, then rotations ``θ(τ) = Θ s(τ) sin(2π f_r τ)``
   about the fixed {W} axes x, y, z. ``s`` is a quintic ramp in and out over ``ramp`` [s], so
   the reference is C² and starts and ends at rest.

:meth:`ShakeTrajectory.sample` returns the desired pose, twist and spatial acceleration, the
``·^des`` terms of (6.93). The angular velocity of a rotation ``R(τ) = exp(θ(τ) e) R₀`` about a
fixed axis is ``θ̇ e`` and its acceleration ``θ̈ e``, exactly.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from coop_envs.quintic import quintic
from coop_envs.spatial import so3_exp

__all__ = ["ObjectReference", "ShakeTrajectory"]

AXES = ("x", "y", "z")


class ObjectReference(NamedTuple):
    """The desired object state at one instant, in {W}."""

    position: np.ndarray  # (3,) [m]
    rotation: np.ndarray  # (3, 3)
    twist: np.ndarray  # (6,) [v; ω] [m/s, rad/s]
    acceleration: np.ndarray  # (6,) [v̇; ω̇]
    phase: str  # "grasp", "lift", "hold", "shake_x" … "rotate_z", "done"


def _blend(u: float) -> tuple[float, float, float]:
    """The quintic blend h(u) and its first two derivatives in u, u clamped to [0, 1]."""
    return quintic(min(max(u, 0.0), 1.0))


@dataclass(frozen=True)
class ShakeTrajectory:
    """The reference of Fig. 6.33 about the box's initial pose.

    Attributes:
        position0: (3,) initial box centre [m]; rotation0 the identity (box axes along {W}).
        amplitude: A, translation amplitude [m].
        frequency: f, translation frequency [Hz].
        angle: Θ, rotation amplitude [rad].
        angular_frequency: f_r, rotation frequency [Hz].
    """

    position0: tuple[float, float, float]
    amplitude: float = 0.02
    frequency: float = 2.5
    angle: float = 0.35
    angular_frequency: float = 2.0
    t_grasp: float = 0.3
    t_lift: float = 0.8
    t_shake: float = 1.2
    lift: float = 0.02
    shake_duration: float = 1.6
    pause: float = 0.3
    ramp: float = 0.3

    def __post_init__(self) -> None:
        for name in ("amplitude", "frequency", "angle", "angular_frequency", "lift"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0):
                raise ValueError(f"{name} must be a finite number ≥ 0, got {value}")
        if not 0 < self.t_grasp < self.t_lift < self.t_shake:
            raise ValueError("need 0 < t_grasp < t_lift < t_shake")
        if not 0 < 2 * self.ramp <= self.shake_duration:
            raise ValueError("need 0 < 2 ramp ≤ shake_duration")

    @property
    def duration(self) -> float:
        """End of the last rotation [s]."""
        return self.t_shake + 6 * (self.shake_duration + self.pause)

    def segments(self) -> list[tuple[str, float, float]]:
        """(phase, start, end) of every phase [s]."""
        out = [("grasp", 0.0, self.t_grasp), ("lift", self.t_grasp, self.t_lift)]
        out.append(("hold", self.t_lift, self.t_shake))
        t = self.t_shake
        for kind in ("shake", "rotate"):
            for axis in AXES:
                out.append((f"{kind}_{axis}", t, t + self.shake_duration))
                t += self.shake_duration + self.pause
        return out

    def _envelope(self, tau: float) -> tuple[float, float, float]:
        r, total = self.ramp, self.shake_duration
        if tau < r:
            h, dh, ddh = _blend(tau / r)
            return h, dh / r, ddh / (r * r)
        if tau > total - r:
            h, dh, ddh = _blend((total - tau) / r)
            return h, -dh / r, ddh / (r * r)
        return 1.0, 0.0, 0.0

    def _oscillation(self, tau: float, amplitude: float, frequency: float):
        s, ds, dds = self._envelope(tau)
        w = 2 * math.pi * frequency
        sn, cs = math.sin(w * tau), math.cos(w * tau)
        return (
            amplitude * s * sn,
            amplitude * (ds * sn + s * w * cs),
            amplitude * (dds * sn + 2 * ds * w * cs - s * w * w * sn),
        )

    def sample(self, t: float) -> ObjectReference:
        """The reference at time ``t`` [s]."""
        p = np.array(self.position0, dtype=float)
        twist, acc = np.zeros(6), np.zeros(6)
        rotation = np.eye(3)
        if t < self.t_grasp:
            return ObjectReference(p, rotation, twist, acc, "grasp")
        h, dh, ddh = _blend((t - self.t_grasp) / (self.t_lift - self.t_grasp))
        span = self.t_lift - self.t_grasp
        p[2] += self.lift * h
        if t < self.t_lift:
            twist[2] = self.lift * dh / span
            acc[2] = self.lift * ddh / span**2
            return ObjectReference(p, rotation, twist, acc, "lift")
        phase = "hold" if t < self.t_shake else "done"
        for name, start, end in self.segments()[3:]:
            if start <= t < end:
                phase = name
                axis = AXES.index(name[-1])
                if name.startswith("shake"):
                    d, dd, ddd = self._oscillation(t - start, self.amplitude, self.frequency)
                    p[axis] += d
                    twist[axis], acc[axis] = dd, ddd
                else:
                    th, dth, ddth = self._oscillation(t - start, self.angle, self.angular_frequency)
                    e = np.zeros(3)
                    e[axis] = 1.0
                    rotation = so3_exp(th * e)
                    twist[3 + axis], acc[3 + axis] = dth, ddth
                break
            if start <= t < end + self.pause:
                phase = "pause"
                break
        return ObjectReference(p, rotation, twist, acc, phase)
