"""Leader–follower cooperation (§6.4.4, Figs. 6.20–6.21): the arm laws and the follower's steps.

The leader walks at the commanded velocity and its arms are under *impedance* control about
their nominal pose; each follower's arms are under *damping* control, so its hands drift where
the object pulls them, and its steps come from the PD law (6.90) on the displacement of its
hands from their neutral position (:func:`coop_envs.walking.step_pd`).

Both arm laws act on the hand-on-object wrench F_H measured by the wrist F/T sensors. The hand
gives way to the object along ``−(F_H − F_H^des)``: when the object pulls a hand, the hand
holds it back, so F_H points against the pull.

* Impedance (leader), a discrete mass–spring–damper per axis about the nominal pose:
  ``M ẍ + B ẋ + K x = −(F_H − F_H^des)``, x the offset of the hand reference from nominal.
* Damping (follower): ``B ẋ = −(F_H − F_H^des)``, the reference integrates the force error.

Translations and rotations use separate scalar gains; the offsets are expressed in {W}.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from coop_envs._validation import as_finite_array
from coop_envs.spatial import so3_exp_many

__all__ = [
    "ArmDampingLaw",
    "ArmImpedanceLaw",
    "DampingConfig",
    "HandOffsets",
    "ImpedanceConfig",
    "hand_wrench_world",
    "rotate_wrenches",
]


def hand_wrench_world(hand_rotations, hand_wrenches) -> np.ndarray:
    """(n, 6) hand-on-object wrenches rotated from {H_j} to {W} (same point: the grasp frame)."""
    rotations = as_finite_array(hand_rotations, (None, 3, 3), "hand_rotations")
    wrenches = as_finite_array(hand_wrenches, (rotations.shape[0], 6), "hand_wrenches")
    return rotate_wrenches(rotations, wrenches)


def rotate_wrenches(rotations, wrenches) -> np.ndarray:
    """:func:`hand_wrench_world` unchecked (the control loop's own arrays): (n, 6) wrenches
    turned by (n, 3, 3) rotations, force and moment alike."""
    n = len(wrenches)
    return np.einsum("nij,nkj->nki", rotations, wrenches.reshape(n, 2, 3)).reshape(n, 6)


class HandOffsets(NamedTuple):
    """Offsets of the hand references from their nominal poses, in {W}."""

    translation: np.ndarray  # (n, 3) [m]
    rotation: np.ndarray  # (n, 3, 3) applied on the left of the nominal orientation


def _positive(value: float, name: str, owner: str) -> None:
    if not (np.isfinite(value) and value > 0.0):
        raise ValueError(f"{owner}.{name} must be positive, got {value}")


@dataclass(frozen=True)
class ImpedanceConfig:
    """Leader arm impedance per axis: mass [kg | kg·m²], damping [N·s/m | N·m·s/rad] and
    stiffness [N/m | N·m/rad], for translation and rotation; ``period`` the control period [s]."""

    mass: float = 20.0
    damping: float = 4000.0
    stiffness: float = 4000.0
    rot_mass: float = 0.2
    rot_damping: float = 20.0
    rot_stiffness: float = 100.0
    period: float = 0.005

    def __post_init__(self) -> None:
        for name in ("mass", "damping", "stiffness", "rot_mass", "rot_damping", "rot_stiffness"):
            _positive(getattr(self, name), name, "ImpedanceConfig")
        _positive(self.period, "period", "ImpedanceConfig")


@dataclass(frozen=True)
class DampingConfig:
    """Follower arm damping per axis [N·s/m], [N·m·s/rad]; ``period`` [s]; ``max_offset`` bounds
    the drift of each hand reference from nominal [m] (the reach of the arms: the reference is
    held at the bound, documented clip)."""

    damping: float = 6000.0
    rot_damping: float = 15.0
    period: float = 0.005
    max_offset: float = 0.12

    def __post_init__(self) -> None:
        for name in ("damping", "rot_damping", "period", "max_offset"):
            _positive(getattr(self, name), name, "DampingConfig")


class ArmImpedanceLaw:
    """``M ẍ + B ẋ + K x = −(F_H − F_H^des)`` per axis, integrated semi-implicitly."""

    def __init__(self, n_hands: int, config: ImpedanceConfig | None = None) -> None:
        self.config = ImpedanceConfig() if config is None else config
        self.n = int(n_hands)
        self.reset()

    def reset(self) -> None:
        self._x = np.zeros((self.n, 6))
        self._v = np.zeros((self.n, 6))

    def step(self, wrench_error_world) -> HandOffsets:
        """Advance one period with F_H − F_H^des in {W}, (n, 6) [N, N·m]."""
        error = as_finite_array(wrench_error_world, (self.n, 6), "wrench_error_world")
        c = self.config
        m = np.r_[np.full(3, c.mass), np.full(3, c.rot_mass)]
        b = np.r_[np.full(3, c.damping), np.full(3, c.rot_damping)]
        k = np.r_[np.full(3, c.stiffness), np.full(3, c.rot_stiffness)]
        t = c.period
        # semi-implicit Euler on (x, v): unconditionally stable for these positive gains
        self._v = (m * self._v + t * (-error - k * self._x)) / (m + t * b + t * t * k)
        self._x = self._x + t * self._v
        return HandOffsets(self._x[:, :3].copy(), so3_exp_many(self._x[:, 3:]))


class ArmDampingLaw:
    """``B ẋ = −(F_H − F_H^des)`` per axis; the offsets are bounded by ``max_offset``."""

    def __init__(self, n_hands: int, config: DampingConfig | None = None) -> None:
        self.config = DampingConfig() if config is None else config
        self.n = int(n_hands)
        self.reset()

    def reset(self) -> None:
        self._x = np.zeros((self.n, 6))

    @property
    def translation(self) -> np.ndarray:
        """(n, 3) current translation offsets ΔX of (6.90) [m], a copy."""
        return self._x[:, :3].copy()

    def shift(self, translation) -> None:
        """Move the nominal with the robot: subtract a translation (e.g. a step's) from every
        offset, so that the offsets stay relative to the robot's new neutral position."""
        self._x[:, :3] -= as_finite_array(translation, (3,), "translation")

    def step(self, wrench_error_world) -> HandOffsets:
        """Advance one period with F_H − F_H^des in {W}, (n, 6) [N, N·m]."""
        error = as_finite_array(wrench_error_world, (self.n, 6), "wrench_error_world")
        c = self.config
        b = np.r_[np.full(3, c.damping), np.full(3, c.rot_damping)]
        self._x -= c.period * error / b
        norms = np.linalg.norm(self._x[:, :3], axis=1)
        self._x[:, :3] *= np.minimum(1.0, c.max_offset / np.maximum(norms, 1e-300))[:, None]
        return HandOffsets(self._x[:, :3].copy(), so3_exp_many(self._x[:, 3:]))
