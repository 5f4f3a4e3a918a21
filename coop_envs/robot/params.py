"""Parameter sets of the humanoid model: HRP-2 class and the same structure at HOAP-2 scale.

One frozen dataclass holds every number the MJCF generator (:mod:`coop_envs.robot.mjcf`) uses:
link lengths, link masses, sole size, joint ranges, drive armature and damping, servo gains and
the half-sitting posture. Figures come from ``docs/design.md`` ("Reference robots"); where a
figure is not published the value is a plausible choice and is marked so in the field's comment.

Kinematic structure (28 actuated joints, :data:`coop_envs.robot.constants.ACTUATED_JOINTS`):
waist (free-floating base) → per leg hip yaw/roll/pitch, knee, ankle pitch/roll → foot (ankle
F/T) ; waist → chest yaw/pitch → head (fixed) and per arm shoulder pitch/roll/yaw, elbow, wrist
yaw/pitch/roll → hand (wrist F/T). HRP-2's arms have 6 DoF; a 7th (wrist roll) gives redundancy
for the 6D firm grasp. The head has no joints (it only carries mass here).

Inertias: each link is a solid box of the link's mass (:func:`box_inertia`); the same box is the
link's visual geometry, so what you see is what the dynamics use.

HOAP-2 scale: lengths, sole and masses from the HOAP-2 table; unpublished lengths are HRP-2's
times the height ratio ``s_L``; drives follow dynamic similarity under gravity with the mass ratio
``s_M``: torque and kp ∝ s_M s_L, kv ∝ s_M s_L^1.5 (time ∝ s_L^0.5), armature ∝ s_M s_L².
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace

import numpy as np

from coop_envs.robot.constants import NUM_ACTUATED

__all__ = [
    "HOAP2_PARAMS",
    "HRP2_PARAMS",
    "HumanoidParams",
    "InvalidParamsError",
    "box_inertia",
]


class InvalidParamsError(ValueError):
    """A humanoid parameter set is inconsistent (non-positive size or mass, bad range...)."""


def box_inertia(mass: float, size) -> np.ndarray:
    """Principal moments [kg·m²] of a solid box of ``mass`` [kg] and full edge lengths ``size`` [m].

    ``I_x = m (b² + c²) / 12`` and cyclic, for ``size = (a, b, c)``; returns (3,).
    """
    a, b, c = (float(s) for s in size)
    return mass / 12.0 * np.array([b * b + c * c, a * a + c * c, a * a + b * b])


def _deg(*values: float) -> tuple[float, ...]:
    return tuple(math.radians(v) for v in values)


# the link masses of one leg and one arm (``mass_<key>`` fields), for totals and scaling
_LEG_MASS_KEYS = ("hip_yaw", "hip_roll", "thigh", "shank", "ankle_pitch", "ankle_roll", "foot")
_ARM_MASS_KEYS = (
    "shoulder_pitch",
    "shoulder_roll",
    "upper_arm",
    "forearm",
    "wrist_yaw",
    "wrist_pitch",
    "wrist_roll",
    "hand",
)


@dataclass(frozen=True)
class HumanoidParams:
    """Every number of one humanoid model. Lengths [m], masses [kg], angles [rad].

    Joint-range and posture tuples follow the right-side joints of one limb; the left side is
    the mirror image (roll and yaw ranges negated and swapped, pitch ranges kept).
    """

    name: str
    # --- kinematics ---
    hip_offset_y: float  # waist → hip-yaw axis, lateral
    hip_lateral_offset: float  # hip-yaw axis → hip roll/pitch axes, lateral
    thigh_length: float
    shank_length: float
    ankle_height: float  # ankle axes above the sole
    ft_height: float  # ankle F/T sensor frame above the sole (chosen)
    sole_length: float
    sole_width: float
    sole_thickness: float  # sole box height (chosen)
    waist_to_chest: tuple[float, float, float]
    chest_to_shoulder: tuple[float, float, float]  # right shoulder; left mirrored in y
    upper_arm_length: float
    forearm_length: float
    wrist_to_ft: float  # wrist axes → wrist F/T frame, along the hand (chosen)
    wrist_to_grasp: float  # wrist axes → grasp frame, along the hand
    head_offset: tuple[float, float, float]  # chest joint → head centre (chosen to match height)
    head_radius: float
    # link boxes (full edge lengths) for visuals and inertia (chosen)
    waist_size: tuple[float, float, float]
    chest_size: tuple[float, float, float]
    leg_width: float
    arm_width: float
    foot_height: float  # foot body box, between the F/T frame and the sole box
    hand_size: tuple[float, float, float]
    # --- masses ---
    mass_waist: float
    mass_chest_yaw: float
    mass_chest: float
    mass_head: float
    mass_hip_yaw: float
    mass_hip_roll: float
    mass_thigh: float
    mass_shank: float
    mass_ankle_pitch: float
    mass_ankle_roll: float
    mass_foot: float  # below the ankle F/T sensor
    mass_shoulder_pitch: float
    mass_shoulder_roll: float
    mass_upper_arm: float
    mass_forearm: float
    mass_wrist_yaw: float
    mass_wrist_pitch: float
    mass_wrist_roll: float
    mass_hand: float  # beyond the wrist F/T sensor
    # --- joint ranges (right side, (lower, upper)) ---
    leg_range: tuple[tuple[float, float], ...]
    chest_range: tuple[tuple[float, float], ...]
    arm_range: tuple[tuple[float, float], ...]
    # --- drives: reflected rotor inertia [kg·m²], viscous damping [N·m·s/rad] ---
    armature_leg: float
    armature_chest: float
    armature_arm: float
    damping_leg: float
    damping_chest: float
    damping_arm: float
    # --- servos: kp [N·m/rad] of the position actuators, kv [N·m·s/rad] of the velocity ones ---
    kp_leg: float
    kv_leg: float
    kp_chest: float
    kv_chest: float
    kp_arm: float
    kv_arm: float
    # --- contact ---
    floor_solref: tuple[float, float]  # (time constant [s], damping ratio) of sole contacts
    sole_friction: float
    # --- postures (right side; left mirrored) ---
    half_sitting_leg: tuple[float, ...]
    half_sitting_chest: tuple[float, ...]
    half_sitting_arm: tuple[float, ...]
    # arms of the carry posture: hands forward, palms (grasp z) facing +x, fingers down
    carry_arm: tuple[float, ...]

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name.startswith("mass_") and not value > 0.0:
                raise InvalidParamsError(f"{f.name} must be > 0 [kg], got {value}")
            if f.name in _POSITIVE_LENGTHS and not value > 0.0:
                raise InvalidParamsError(f"{f.name} must be > 0 [m], got {value}")
        if len(self.carry_arm) != 7:
            raise InvalidParamsError(f"carry_arm must have 7 entries, got {len(self.carry_arm)}")
        for k, ((lo, hi), q) in enumerate(zip(self.arm_range, self.carry_arm, strict=True)):
            if not lo <= q <= hi:
                raise InvalidParamsError(
                    f"carry_arm[{k}] = {q:.4f} rad is outside arm_range[{k}] = ({lo:.4f}, {hi:.4f})"
                )
        for name, count in (("leg", 6), ("chest", 2), ("arm", 7)):
            ranges = getattr(self, f"{name}_range")
            posture = getattr(self, f"half_sitting_{name}")
            if len(ranges) != count or len(posture) != count:
                raise InvalidParamsError(
                    f"{name}_range and half_sitting_{name} must have {count} entries, "
                    f"got {len(ranges)} and {len(posture)}"
                )
            for k, ((lo, hi), q) in enumerate(zip(ranges, posture, strict=True)):
                if not lo < hi:
                    raise InvalidParamsError(
                        f"{name}_range[{k}] must have lower < upper, got {(lo, hi)}"
                    )
                if not lo <= q <= hi:
                    raise InvalidParamsError(
                        f"half_sitting_{name}[{k}] = {q:.4f} rad is outside {name}_range[{k}] = "
                        f"({lo:.4f}, {hi:.4f})"
                    )
        if not 0.0 < self.ft_height < self.ankle_height - self.sole_thickness:
            raise InvalidParamsError(
                f"ft_height must lie between the sole top ({self.sole_thickness}) and the ankle "
                f"({self.ankle_height}), got {self.ft_height}"
            )
        if not 0.0 < self.wrist_to_ft < self.wrist_to_grasp:
            raise InvalidParamsError(
                f"wrist_to_ft must lie in (0, wrist_to_grasp = {self.wrist_to_grasp}), "
                f"got {self.wrist_to_ft}"
            )

    @property
    def total_mass(self) -> float:
        """Sum of all link masses [kg]."""
        leg = sum(getattr(self, f"mass_{k}") for k in _LEG_MASS_KEYS)
        arm = sum(getattr(self, f"mass_{k}") for k in _ARM_MASS_KEYS)
        body = self.mass_waist + self.mass_chest_yaw + self.mass_chest + self.mass_head
        return body + 2.0 * (leg + arm)

    def half_sitting(self) -> np.ndarray:
        """The half-sitting joint angles [rad] in :data:`ACTUATED_JOINTS` order, (28,)."""
        return self._posture(self.half_sitting_arm)

    def carry_posture(self) -> np.ndarray:
        """Half-sitting legs and chest with the arms of :attr:`carry_arm`, (28,) [rad]."""
        return self._posture(self.carry_arm)

    def _posture(self, arm) -> np.ndarray:
        right_leg = np.asarray(self.half_sitting_leg)
        right_arm = np.asarray(arm)
        q = np.concatenate(
            [
                right_leg,
                right_leg * _MIRROR_LEG,
                np.asarray(self.half_sitting_chest),
                right_arm,
                right_arm * _MIRROR_ARM,
            ]
        )
        assert q.shape == (NUM_ACTUATED,)
        return q


_POSITIVE_LENGTHS = {
    "thigh_length",
    "shank_length",
    "ankle_height",
    "sole_length",
    "sole_width",
    "sole_thickness",
    "upper_arm_length",
    "forearm_length",
    "wrist_to_grasp",
    "head_radius",
    "leg_width",
    "arm_width",
    "foot_height",
    "hip_offset_y",
}
# Mirror of a right-side angle onto the left side: roll and yaw change sign, pitch does not.
_MIRROR_LEG = np.array([-1.0, -1.0, 1.0, 1.0, 1.0, -1.0])
_MIRROR_ARM = np.array([1.0, -1.0, -1.0, 1.0, -1.0, 1.0, -1.0])


HRP2_PARAMS = HumanoidParams(
    name="hrp2_like",
    hip_offset_y=0.060,
    hip_lateral_offset=0.035,
    thigh_length=0.300,
    shank_length=0.300,
    ankle_height=0.105,
    ft_height=0.040,
    sole_length=0.217,
    sole_width=0.138,
    sole_thickness=0.020,
    waist_to_chest=(0.032, 0.0, 0.348),
    chest_to_shoulder=(0.008, -0.250, 0.181),
    upper_arm_length=0.25,
    forearm_length=0.25,
    wrist_to_ft=0.03,
    wrist_to_grasp=0.09,
    # standing straight: hips 0.705 m above the soles, + 0.348 + 0.377 + 0.11 = 1.54 m
    head_offset=(0.0, 0.0, 0.377),
    head_radius=0.11,
    waist_size=(0.20, 0.26, 0.16),
    chest_size=(0.22, 0.32, 0.36),
    leg_width=0.10,
    arm_width=0.08,
    foot_height=0.020,
    hand_size=(0.05, 0.09, 0.10),
    mass_waist=15.0,
    mass_chest_yaw=1.0,
    mass_chest=11.3,
    mass_head=1.4,
    mass_hip_yaw=1.0,
    mass_hip_roll=1.0,
    mass_thigh=2.1,
    mass_shank=1.75,
    mass_ankle_pitch=0.3,
    mass_ankle_roll=1.0,
    mass_foot=1.0,
    mass_shoulder_pitch=0.9,
    mass_shoulder_roll=0.9,
    mass_upper_arm=1.6,
    mass_forearm=1.3,
    mass_wrist_yaw=0.2,
    mass_wrist_pitch=0.2,
    mass_wrist_roll=0.2,
    mass_hand=0.2,
    leg_range=(
        _deg(-45, 30),
        _deg(-35, 20),
        _deg(-125, 42),
        _deg(-2, 150),
        _deg(-75, 42),
        _deg(-20, 35),
    ),
    chest_range=(_deg(-45, 45), _deg(-5, 60)),
    # shoulder pitch, roll, yaw, elbow, wrist yaw, pitch (HRP-2), wrist roll (ours, ±92° chosen)
    arm_range=(
        _deg(-180, 60),
        _deg(-95, 10),
        _deg(-92, 92),
        _deg(-137, 2),
        _deg(-92, 92),
        _deg(-92, 92),
        _deg(-92, 92),
    ),
    armature_leg=0.5,
    armature_chest=0.5,
    armature_arm=0.1,
    damping_leg=1.0,
    damping_chest=1.0,
    damping_arm=0.5,
    kp_leg=10000.0,
    kv_leg=100.0,
    kp_chest=10000.0,
    kv_chest=100.0,
    kp_arm=3000.0,
    kv_arm=30.0,
    floor_solref=(0.004, 1.0),
    sole_friction=1.0,
    half_sitting_leg=_deg(0, 0, -26, 50, -24, 0),
    half_sitting_chest=_deg(0, 0),
    # HRP-2's half-sitting arms (15, -10, 0, -30, 0, 0) plus our wrist roll 0
    half_sitting_arm=_deg(15, -10, 0, -30, 0, 0, 0),
    # shoulder pitch s and elbow e in the sagittal plane, wrist yaw −90° turns the palm forward,
    # wrist roll s + e keeps the hand vertical (fingers down): palm normal along +x
    carry_arm=_deg(-20, 0, 0, -60, -90, 0, -80),
)


def _hoap2_params() -> HumanoidParams:
    p = HRP2_PARAMS
    s_l = 0.50 / 1.54  # height ratio
    hoap2_mass = 0.50 + 2.38 + 0.09 + 2 * 1.27 + 2 * 0.83  # torso, pelvis, head, legs, arms
    s_m = hoap2_mass / p.total_mass
    scale_len = {
        "ft_height",
        "sole_thickness",
        "wrist_to_ft",
        "wrist_to_grasp",
        "head_radius",
        "leg_width",
        "arm_width",
        "foot_height",
    }
    values = {k: getattr(p, k) * s_l for k in scale_len}
    values.update(
        {
            k: tuple(s_l * v for v in getattr(p, k))
            for k in (
                "waist_to_chest",
                "chest_to_shoulder",
                "head_offset",
                "waist_size",
                "chest_size",
                "hand_size",
            )
        }
    )
    # HOAP-2 figures (docs/design.md)
    values.update(
        hip_offset_y=0.039 - p.hip_lateral_offset * s_l,
        hip_lateral_offset=p.hip_lateral_offset * s_l,
        thigh_length=0.100,
        shank_length=0.100,
        ankle_height=0.035,
        sole_length=0.094,
        sole_width=0.062,
        chest_to_shoulder=(p.chest_to_shoulder[0] * s_l, -0.199 / 2, p.chest_to_shoulder[2] * s_l),
        upper_arm_length=0.101,
        forearm_length=0.100,
    )
    # masses: HOAP-2's pelvis, torso, head, per-leg and per-arm totals, split like HRP-2's links
    leg_keys, arm_keys = _LEG_MASS_KEYS, _ARM_MASS_KEYS
    hrp2_leg = sum(getattr(p, f"mass_{k}") for k in leg_keys)
    hrp2_arm = sum(getattr(p, f"mass_{k}") for k in arm_keys)
    values.update({f"mass_{k}": getattr(p, f"mass_{k}") * 1.27 / hrp2_leg for k in leg_keys})
    values.update({f"mass_{k}": getattr(p, f"mass_{k}") * 0.83 / hrp2_arm for k in arm_keys})
    hrp2_torso = p.mass_chest_yaw + p.mass_chest
    values.update(
        mass_waist=0.50,
        mass_chest_yaw=2.38 * p.mass_chest_yaw / hrp2_torso,
        mass_chest=2.38 * p.mass_chest / hrp2_torso,
        mass_head=0.09,
    )
    torque = s_m * s_l
    values.update(
        {f"kp_{g}": getattr(p, f"kp_{g}") * torque for g in ("leg", "chest", "arm")}
        | {
            f"kv_{g}": getattr(p, f"kv_{g}") * torque * math.sqrt(s_l)
            for g in ("leg", "chest", "arm")
        }
        | {
            f"armature_{g}": getattr(p, f"armature_{g}") * s_m * s_l**2
            for g in ("leg", "chest", "arm")
        }
        | {
            f"damping_{g}": getattr(p, f"damping_{g}") * torque * math.sqrt(s_l)
            for g in ("leg", "chest", "arm")
        }
    )
    return replace(p, name="hoap2_like", **values)


HOAP2_PARAMS = _hoap2_params()
