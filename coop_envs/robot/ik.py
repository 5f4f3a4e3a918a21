"""Whole-body inverse kinematics of a humanoid with the stacked Jacobian of (6.89), §6.4.2.

Each control step the walking pattern generator gives the CoM and the swing-foot references, the
cooperative controller the hand references (6.87); this module turns them into joint targets::

    q_des = q ⊕ ^{F_st}J⁺ ^{F_st}δX^ref                                       (6.89)

with the stacked task errors and Jacobian, all relative to the stance-foot frame {F_st}::

    δX = [δX_C; δX_Fsw; δX_Hl; δX_Hr]              # (24,)
    δX_• = [^{F_st}r_•^des − ^{F_st}r_•; (ln ^{F_st}R_•ᵀ ^{F_st}R_•^des)^∨]

δX_C holds the CoM position and the orientation of the waist ("rotation of the CoM" in the
chapter). The error convention is that of :func:`coop_envs.spatial.pose_error`: the position part
in {F_st}, the orientation part in the current frame of the task body.

Jacobian. The returned stacked Jacobian is ``J = −∂δX/∂q`` exactly, so that
``δX(q ⊕ δq) = δX(q) − J δq + O(δq²)`` and (6.89) is a Gauss–Newton step. Its rows are, for a task
point r with body rotation R and the stance foot (p_st, R_st), from LOCAL_WORLD_ALIGNED frame
Jacobians ``[J_v; J_ω]`` and the CoM Jacobian::

    J_pos = R_stᵀ (J_v − J_v,st + [d×] J_ω,st),    d = r − p_st              # (3, nv)
    J_rot = Jlog(E) Eᵀ Rᵀ (J_ω − J_ω,st),          E = ^{F_st}Rᵀ ^{F_st}R^des # (3, nv)

``Jlog(E)`` (the inverse right Jacobian of SO(3)) is the identity at zero error; with it the step
is exact to first order for any error. A hand held relative to the waist (below) has the same rows
with the waist frame in place of {F_st}. Because everything is relative to {F_st}, a rigid motion of
the whole robot leaves the errors unchanged: the six free-flyer columns of J are zero, and the
unknowns of the least-squares problem are the actuated joints only. The free flyer is then found
exactly, not linearised, from the hard constraint that the stance foot does not move: after the
joint update the base is moved rigidly so that {F_st} is back at its pose of the call's input.

Supports. The stance foot alternates between calls (``IKTargets.stance``). Without a swing-foot
target the robot is in double support: the other foot is held at its pose relative to {F_st} in
the input configuration (its error is zero there). A hand without a target is held at its pose
relative to the waist in the input configuration, so that a robot walking free keeps its arms.

Solver. Damped least squares with joint limits, a strictly convex box-constrained QP::

    min_δq  ½‖W (J δq − δX)‖² + ½λ²‖δq‖² + ½w_p²‖N (δq − (q_nom ⊖ q))‖²
    s.t.    q_min − q ≤ δq ≤ q_max − q                                 (actuated joints only)

solved exactly by a primal active-set method (the free-joint Newton solve is clamped at the first
bound it would cross; a bound whose multiplier has the wrong sign is released). N = I − J⁺J is the
projector on the null space of the tasks, so the posture regulariser toward ``q_nom`` (to keep the
knees bent, for instance) does not bias the fixed point of the tasks: at a fixed point δq = 0 the
task gradient (in the range of Jᵀ) and the posture gradient (in the null space) vanish
separately. The damping λ vanishes at the fixed point as well, so iterating (:meth:`solve`)
converges to the targets when they are reachable and to a constrained local minimum of
``‖W δX‖`` (a KKT point of the limits) when they are not. :meth:`step` performs a fixed number of
warm-started iterations per control step (two in the feasibility study of docs/design.md).
"""

from __future__ import annotations

import difflib
import weakref
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import pinocchio as pin
from scipy.linalg.lapack import dposv as _dposv

from coop_envs._validation import as_array, as_finite_array
from coop_envs.spatial import check_rotation

__all__ = [
    "TASK_ROWS",
    "FrameNotFoundError",
    "IKRequest",
    "IKResult",
    "IKTargets",
    "IKWeights",
    "Pose",
    "UnsupportedModelError",
    "WholeBodyIK",
    "step_batch",
]

# Rows of the stacked error and Jacobian of (6.89): δX_C (CoM position, waist orientation), δX_Fsw,
# δX_Hl, δX_Hr; each 6D block is [position; orientation].
TASK_ROWS: dict[str, slice] = {
    "com": slice(0, 3),
    "waist": slice(3, 6),
    "swing_foot": slice(6, 12),
    "left_hand": slice(12, 18),
    "right_hand": slice(18, 24),
}
_N_ROWS = 24
# Free-flyer DoFs, the first joint's share of q and v.
_NQ_ROOT, _NV_ROOT = 7, 6
# Bounds at or beyond this magnitude are read as "no limit" (Pinocchio fills unlimited joints with
# ±max double).
_NO_LIMIT = 1e300
_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
# [d×] = (d @ _SKEW_GENERATORS).reshape(3, 3): the generators of so(3), flattened row-major.
_SKEW_GENERATORS = np.array(
    [
        [0.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0],
        [0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    ]
)
# Tolerance of the unit-norm check of the free-flyer quaternion.
_QUATERNION_TOLERANCE = 1e-6
# Step below which [rad or m, max over joints] :meth:`WholeBodyIK.solve` reports that it stalled.
_STALL_STEP = 1e-12


def _frozen(array: np.ndarray) -> np.ndarray:
    """A read-only copy, so that a frozen dataclass does not alias the caller's array."""
    array = array.copy()
    array.setflags(write=False)
    return array


class FrameNotFoundError(ValueError):
    """A frame name given to :class:`WholeBodyIK` is not a frame of the model."""


class UnsupportedModelError(ValueError):
    """The Pinocchio model does not have the structure the whole-body IK needs."""


@dataclass(frozen=True)
class Pose:
    """A target pose: position [m] (3,) and rotation (3, 3) of a frame, in the frame of
    :attr:`IKTargets.frame`."""

    position: np.ndarray
    rotation: np.ndarray

    def __post_init__(self) -> None:
        position = as_finite_array(self.position, (3,), "position")
        object.__setattr__(self, "position", _frozen(position))
        object.__setattr__(self, "rotation", _frozen(check_rotation(self.rotation, "rotation")))

    @classmethod
    def from_se3(cls, placement: pin.SE3) -> Pose:
        """The pose of a ``pin.SE3`` placement."""
        return cls(placement.translation, placement.rotation)


@dataclass(frozen=True)
class IKTargets:
    """The references of one IK call, (6.89).

    Attributes:
        stance: ``"left"`` or ``"right"``, the stance foot {F_st} of this call.
        com_position: ^{F_st}r_C^des, the CoM target [m] (3,).
        waist_rotation: ^{F_st}R_C^des, the waist orientation target (3, 3).
        swing_foot: the swing-foot sole target; ``None`` in double support, where the other foot
            is held at its pose relative to {F_st} in the input configuration.
        left_hand, right_hand: grasp-frame targets; ``None`` holds that hand at its pose relative
            to the waist in the input configuration.
        frame: ``"stance"`` when the targets are expressed in {F_st} as in (6.89), ``"world"`` when
            in {W}; world targets are mapped to {F_st} with the stance-foot pose of the input
            configuration, which the IK keeps fixed.
    """

    stance: str
    com_position: np.ndarray
    waist_rotation: np.ndarray
    swing_foot: Pose | None = None
    left_hand: Pose | None = None
    right_hand: Pose | None = None
    frame: str = "stance"

    def __post_init__(self) -> None:
        if self.stance not in ("left", "right"):
            raise ValueError(f"stance must be 'left' or 'right', got {self.stance!r}")
        if self.frame not in ("stance", "world"):
            raise ValueError(f"frame must be 'stance' or 'world', got {self.frame!r}")
        com = as_finite_array(self.com_position, (3,), "com_position")
        object.__setattr__(self, "com_position", _frozen(com))
        waist = check_rotation(self.waist_rotation, "waist_rotation")
        object.__setattr__(self, "waist_rotation", _frozen(waist))
        for name in ("swing_foot", "left_hand", "right_hand"):
            value = getattr(self, name)
            if value is not None and not isinstance(value, Pose):
                raise TypeError(f"{name} must be a Pose or None, got {type(value).__name__}")

    @property
    def double_support(self) -> bool:
        """True without a swing-foot target: both feet are held."""
        return self.swing_foot is None


def _weight_rows(value, size: int, name: str) -> np.ndarray:
    array = np.asarray(value, dtype=float)
    if array.ndim == 0:
        array = np.full(size, float(array))
    array = as_array(array, (size,), name)
    if not np.all(np.isfinite(array)) or np.any(array <= 0.0):
        raise ValueError(f"{name} must be positive and finite, got {value!r}")
    return array


@dataclass(frozen=True)
class IKWeights:
    """Task weights W of (6.89), a scalar or one per row: [position; orientation] for 6D tasks.

    The weights multiply errors in [m] and [rad]; the default weighs 1 m like 1 rad.

    Attributes:
        com: CoM position, (3,) or scalar.
        waist: waist orientation, (3,) or scalar.
        swing_foot: swing foot (or the held foot in double support), (6,) or scalar.
        hand: each hand, (6,) or scalar.
    """

    com: float | np.ndarray = 1.0
    waist: float | np.ndarray = 1.0
    swing_foot: float | np.ndarray = 1.0
    hand: float | np.ndarray = 1.0

    def __post_init__(self) -> None:
        for name, size in (("com", 3), ("waist", 3), ("swing_foot", 6), ("hand", 6)):
            object.__setattr__(
                self, name, _frozen(_weight_rows(getattr(self, name), size, f"weights.{name}"))
            )

    def rows(self) -> np.ndarray:
        """The (24,) diagonal of W in the row layout of :data:`TASK_ROWS`."""
        return np.concatenate([self.com, self.waist, self.swing_foot, self.hand, self.hand])


class IKResult(NamedTuple):
    """The outcome of an IK call.

    Attributes:
        q: the desired configuration q_des (nq,); its free flyer keeps the stance foot where it
            was in the input configuration.
        errors: the stacked task errors δX at ``q`` (24,), layout :data:`TASK_ROWS` [m, rad].
        iterations: the number of least-squares updates made.
        converged: ``max |errors| ≤ tolerance`` (always False from :meth:`WholeBodyIK.step`,
            which has no tolerance).
        saturated: (na,) mask of the actuated joints held at a limit by the last update.
    """

    q: np.ndarray
    errors: np.ndarray
    iterations: int
    converged: bool
    saturated: np.ndarray

    @property
    def max_error(self) -> float:
        """``max |δX|`` over all rows [m or rad]."""
        return float(np.abs(self.errors).max())


def _solve_spd(matrix, vector):
    """``matrix⁻¹ vector`` for a symmetric positive-definite matrix (LAPACK Cholesky)."""
    _, solution, info = _dposv(matrix, vector)
    if info != 0:
        raise np.linalg.LinAlgError(
            f"the damped least-squares matrix is not positive definite (LAPACK info {info})"
        )
    return solution


def _null_space_projector(jacobian) -> np.ndarray:
    """``N = I − J⁺J`` (n, n) of a (m, n) Jacobian, m ≤ n.

    ``I − Jᵀ(JJᵀ)⁻¹J`` by Cholesky when J has full row rank (a fifth of the cost of an SVD); an
    SVD with a rank threshold when it does not, or when the result fails ``‖J N‖ ≤ 1e-9 ‖J‖``.
    """
    n = jacobian.shape[1]
    _, solved, info = _dposv(jacobian @ jacobian.T, jacobian)  # (JJᵀ)⁻¹J, (m, n)
    if info == 0:
        projector = np.eye(n) - jacobian.T @ solved
        scale = max(1.0, float(np.abs(jacobian).max()))
        if np.abs(jacobian @ projector).max() <= 1e-9 * scale:
            return projector
    _, singular, vt = np.linalg.svd(jacobian, full_matrices=True)
    rank = int(np.sum(singular > 1e-10 * max(1.0, singular[0])))
    null_basis = vt[rank:]  # (n − rank, n)
    return null_basis.T @ null_basis


def _box_qp(hessian, gradient, lower, upper, max_iterations):
    """Minimise ``½xᵀHx − gᵀx`` subject to ``lower ≤ x ≤ upper`` (H positive definite).

    Primal active-set method started from the feasible point ``clip(0, lower, upper)``; returns
    ``(x, at_bound)``. Every iterate is feasible and the cost decreases monotonically, so the
    result is usable even in the (not observed) case that ``max_iterations`` runs out.
    """
    at_lower = lower >= 0.0
    at_upper = upper <= 0.0
    if not (at_lower.any() or at_upper.any()):
        # The usual case at a control step: the unconstrained step is feasible.
        x = _solve_spd(hessian, gradient)
        if (x > lower).all() and (x < upper).all():
            return x, at_lower
    return _box_qp_active_set(hessian, gradient, lower, upper, at_lower, at_upper, max_iterations)


def _box_qp_active_set(hessian, gradient, lower, upper, at_lower, at_upper, max_iterations):
    """:func:`_box_qp` past its first check: the active-set iterations from
    ``clip(0, lower, upper)``, with the bounds active at 0 (``at_lower``, ``at_upper``, updated
    in place)."""
    x = np.clip(0.0, lower, upper)
    scale = max(1.0, float(np.abs(gradient).max()))
    for _ in range(max_iterations):
        free = ~(at_lower | at_upper)
        if free.any():
            fixed = ~free
            rhs = gradient[free] - hessian[np.ix_(free, fixed)] @ x[fixed]
            step = _solve_spd(hessian[np.ix_(free, free)], rhs) - x[free]
            x_free = x[free]
            room = np.where(step > 0.0, upper[free] - x_free, lower[free] - x_free)
            with np.errstate(divide="ignore", invalid="ignore"):
                ratio = np.where(step != 0.0, room / step, np.inf)
            blocking = int(np.argmin(ratio))
            alpha = float(ratio[blocking])
            if alpha < 1.0:
                x[free] = x_free + alpha * step
                index = np.flatnonzero(free)[blocking]
                if step[blocking] > 0.0:
                    x[index] = upper[index]
                    at_upper[index] = True
                else:
                    x[index] = lower[index]
                    at_lower[index] = True
                continue
            x[free] = x_free + step
        residual = hessian @ x - gradient  # ∇ of the cost; a bound's multiplier
        wrong_sign = np.where(at_lower, -residual, 0.0) + np.where(at_upper, residual, 0.0)
        worst = int(np.argmax(wrong_sign))
        if wrong_sign[worst] <= 1e-12 * scale:
            break
        at_lower[worst] = at_upper[worst] = False
    return x, at_lower | at_upper


class WholeBodyIK:
    """Whole-body IK (6.89) of one humanoid with a free-flyer root, §6.4.2.

    Generic over Pinocchio models whose first joint is ``pin.JointModelFreeFlyer()`` (e.g. an
    MJCF loaded with ``pin.buildModelFromMJCFAndRootJoint(path, pin.JointModelFreeFlyer())``).
    Joint limits are enforced on the joints whose q and v have the same size (revolute, prismatic);
    other joints (spherical, unbounded revolute) are integrated on their manifold without limits.
    Frame ids, index arrays and buffers are precomputed; one instance owns one ``pin.Data`` and is
    not thread-safe.

    Args:
        model: the robot model.
        left_sole, right_sole: frames of the soles, {F_st} when that foot is the stance foot.
        left_hand, right_hand: the hand grasp frames {H_l}, {H_r}.
        waist: the frame whose orientation is the "rotation of the CoM" of (6.89).
        weights: the task weights W.
        damping: λ > 0 of the damped least squares [same units as the weighted errors].
        nominal_posture: q_nom (nq,) of the null-space posture regulariser, e.g. the
            half-sitting posture; defaults to the neutral configuration (straight knees). Only its
            actuated joints matter.
        posture_weight: w_p ≥ 0 of the posture regulariser; 0 disables it.
    """

    def __init__(
        self,
        model: pin.Model,
        *,
        left_sole: str,
        right_sole: str,
        left_hand: str,
        right_hand: str,
        waist: str,
        weights: IKWeights | None = None,
        damping: float = 1e-2,
        nominal_posture=None,
        posture_weight: float = 0.0,
    ) -> None:
        if not isinstance(model, pin.Model):
            raise TypeError(f"model must be a pinocchio.Model, got {type(model).__name__}")
        if model.njoints < 2 or model.joints[1].shortname() != "JointModelFreeFlyer":
            got = model.joints[1].shortname() if model.njoints >= 2 else "no joint"
            raise UnsupportedModelError(
                "the model's first joint must be a free flyer (build it with "
                f"pin.JointModelFreeFlyer() as root joint), got {got}"
            )
        self.model = model
        self.data = model.createData()
        self.nq, self.nv = model.nq, model.nv
        self.na = model.nv - _NV_ROOT

        names = {
            "left_sole": left_sole,
            "right_sole": right_sole,
            "left_hand": left_hand,
            "right_hand": right_hand,
            "waist": waist,
        }
        ids = {role: self._frame_id(name, role) for role, name in names.items()}
        seen: dict[int, str] = {}
        for role, frame_id in ids.items():
            if frame_id in seen:
                raise ValueError(
                    f"{seen[frame_id]} and {role} must be different frames, both are "
                    f"{names[role]!r}"
                )
            seen[frame_id] = role
        self.frame_ids = ids
        self._sole_ids = {"left": ids["left_sole"], "right": ids["right_sole"]}

        self.weights = IKWeights() if weights is None else weights
        if not isinstance(self.weights, IKWeights):
            raise TypeError(f"weights must be IKWeights, got {type(self.weights).__name__}")
        self._weight_rows = self.weights.rows()  # (24,)
        if not (np.isfinite(damping) and damping > 0.0):
            raise ValueError(f"damping must be positive and finite, got {damping!r}")
        if not (np.isfinite(posture_weight) and posture_weight >= 0.0):
            raise ValueError(
                f"posture_weight must be non-negative and finite, got {posture_weight!r}"
            )
        self.damping = float(damping)
        self.posture_weight = float(posture_weight)
        if nominal_posture is None:
            nominal_posture = pin.neutral(model)
        self.nominal_posture = self._check_configuration(nominal_posture, "nominal_posture")

        # Box limits on the actuated velocity coordinates: only where a joint's q and v coincide.
        lower = np.full(self.na, -np.inf)
        upper = np.full(self.na, np.inf)
        limited_q, limited_v = [], []
        for joint in model.joints[2:]:
            if joint.nq == joint.nv:
                limited_q.extend(range(joint.idx_q, joint.idx_q + joint.nq))
                limited_v.extend(range(joint.idx_v - _NV_ROOT, joint.idx_v - _NV_ROOT + joint.nv))
        self._limited_q = np.array(limited_q, dtype=int)
        self._limited_v = np.array(limited_v, dtype=int)
        q_min = model.lowerPositionLimit[self._limited_q]
        q_max = model.upperPositionLimit[self._limited_q]
        lower[self._limited_v] = np.where(q_min > -_NO_LIMIT, q_min, -np.inf)
        upper[self._limited_v] = np.where(q_max < _NO_LIMIT, q_max, np.inf)
        if np.any(lower > upper):
            bad = int(np.flatnonzero(lower > upper)[0])
            raise UnsupportedModelError(
                f"actuated velocity coordinate {bad} has lower limit {lower[bad]} above its "
                f"upper limit {upper[bad]}"
            )
        self.lower_limits, self.upper_limits = lower, upper  # (na,) [rad or m]
        self._clip_lower = lower[self._limited_v]
        self._clip_upper = upper[self._limited_v]
        self._root_placement = model.jointPlacements[1]
        self._root_placement_inverse = model.jointPlacements[1].inverse()

        # Buffers of one evaluation.
        nv = self.nv
        self._dq = np.zeros(nv)
        self._frame_jacobians = np.zeros((5, 6, nv))  # stance, waist, swing, left, right hand
        self._point_jacobians = np.zeros((4, 3, nv))  # CoM, swing, left, right hand
        self._jacobian = np.zeros((4, 2, 3, nv))
        self._errors = np.zeros((4, 2, 3))
        self._jlog = np.zeros((4, 3, 3))
        self._reference_index = np.zeros(4, dtype=int)
        self._diagonal = np.diag_indices(self.na)
        # Per frame of the tasks, the velocity coordinates that move it: the columns where its
        # LOCAL_WORLD_ALIGNED Jacobian is that of the joints (zero elsewhere).
        self._support_columns = {}
        for frame_id in ids.values():
            columns = np.zeros(nv, dtype=bool)
            for joint in model.supports[model.frames[frame_id].parentJoint]:
                if joint > 0:
                    joint_model = model.joints[joint]
                    columns[joint_model.idx_v : joint_model.idx_v + joint_model.nv] = True
            self._support_columns[frame_id] = columns
        # what step_batch needs equal across the robots it stacks, besides the damping and the
        # posture weight (the arrays are this instance's own and do not change)
        self._batch_key = (
            nv,
            self._weight_rows.tobytes(),
            self._limited_q.tobytes(),
            self._limited_v.tobytes(),
        )
        self._bind_views()

    def _bind_views(self) -> None:
        """Numpy views of the fields of ``self.data`` that :func:`step_batch` reads (each
        attribute access of Pinocchio builds a new array object; the views alias the data's
        memory, which does not move for the data's life): per task frame its placement's
        rotation and translation, the joint Jacobians ``J`` (6, nv, {W}), the CoM and its
        Jacobian. Rebound on unpickling and copies (:meth:`__setstate__`), and by
        :func:`step_batch` when ``self.data`` was replaced."""
        data = self.data
        placements = data.oMf
        self._frame_views = {
            frame_id: (placements[frame_id].rotation, placements[frame_id].translation)
            for frame_id in self.frame_ids.values()
        }
        self._data_views = (data.J, data.com[0], data.Jcom)
        self._views_of = data
        self._batch_frames_of = {}  # _batch_frames per (stance, swing) sole, on these views

    def _batch_frames(self, stance_id: int, swing_id: int) -> tuple:
        """What :class:`_IKBatch` reads of this robot with the stance sole ``stance_id``: the
        five task frames (stance, waist, swing, left hand, right hand), their placements'
        rotation and translation views and the columns outside their support (5, nv) bool;
        kept per (stance, swing) while the views stay bound."""
        frames = self._batch_frames_of.get((stance_id, swing_id))
        if frames is None:
            ids = self.frame_ids
            frame_ids = (stance_id, ids["waist"], swing_id, ids["left_hand"], ids["right_hand"])
            views = self._frame_views
            frames = (
                frame_ids,
                [views[i][0] for i in frame_ids],
                [views[i][1] for i in frame_ids],
                ~np.array([self._support_columns[i] for i in frame_ids]),
            )
            self._batch_frames_of[(stance_id, swing_id)] = frames
        return frames

    def __getstate__(self) -> dict:
        state = self.__dict__.copy()
        del state["_frame_views"], state["_data_views"], state["_views_of"]
        del state["_batch_frames_of"]
        state.pop("_stacked_limits", None)
        return state

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        self._bind_views()

    # ----------------------------------------------------------------------------- validation
    def _frame_id(self, name: str, role: str) -> int:
        if not isinstance(name, str):
            raise TypeError(f"{role} must be a frame name (str), got {type(name).__name__}")
        if self.model.existFrame(name):
            return int(self.model.getFrameId(name))
        all_names = [frame.name for frame in self.model.frames]
        close = difflib.get_close_matches(name, all_names, n=3)
        hint = f"did you mean {', '.join(map(repr, close))}?" if close else "no similar name"
        raise FrameNotFoundError(
            f"{role} frame {name!r} is not a frame of the model ({len(all_names)} frames); {hint}"
        )

    def _check_configuration(self, q, name: str = "q") -> np.ndarray:
        q = as_finite_array(q, (self.nq,), name).copy()
        norm = float(np.linalg.norm(q[3:_NQ_ROOT]))
        if abs(norm - 1.0) > _QUATERNION_TOLERANCE:
            raise ValueError(
                f"{name}[3:7] (the free-flyer quaternion x, y, z, w) must have unit norm, "
                f"got norm {norm:.6g}"
            )
        return q

    # ----------------------------------------------------------------------------- kinematics
    def _forward(self, q, with_jacobians: bool) -> None:
        model, data = self.model, self.data
        if with_jacobians:
            pin.computeJointJacobians(model, data, q)
            pin.jacobianCenterOfMass(model, data, False)
        else:
            pin.forwardKinematics(model, data, q)
            pin.centerOfMass(model, data, q, False)
        pin.updateFramePlacements(model, data)

    def _references(self, q, targets: IKTargets):
        """Targets of the four position and four orientation blocks and their reference frames.

        Returns ``(position_des (4, 3), rotation_des (4, 3, 3), hand_held (2,) bool)``: CoM,
        swing foot, left and right hand positions; waist, swing foot, left and right hand
        rotations. CoM, waist and swing-foot targets are in {F_st}; a held hand's in the waist
        frame, other hands' in {F_st}.
        The caller has run the kinematics at q (:meth:`_forward`).
        """
        oMf = self.data.oMf
        stance_id = self._sole_ids[targets.stance]
        swing_id = self._sole_ids["right" if targets.stance == "left" else "left"]
        stance = oMf[stance_id]
        waist = oMf[self.frame_ids["waist"]]
        to_stance = stance.inverse() if targets.frame == "world" else pin.SE3.Identity()

        position_des = np.empty((4, 3))
        rotation_des = np.empty((4, 3, 3))
        position_des[0] = to_stance.act(targets.com_position)
        rotation_des[0] = to_stance.rotation @ targets.waist_rotation
        if targets.swing_foot is None:
            held = stance.actInv(oMf[swing_id])
        else:
            held = to_stance * pin.SE3(targets.swing_foot.rotation, targets.swing_foot.position)
        position_des[1], rotation_des[1] = held.translation, held.rotation
        hand_held = np.zeros(2, dtype=bool)
        for k, (pose, role) in enumerate(
            ((targets.left_hand, "left_hand"), (targets.right_hand, "right_hand"))
        ):
            if pose is None:
                hand_held[k] = True
                target = waist.actInv(oMf[self.frame_ids[role]])
            else:
                target = to_stance * pin.SE3(pose.rotation, pose.position)
            position_des[2 + k], rotation_des[2 + k] = target.translation, target.rotation
        return stance_id, swing_id, position_des, rotation_des, hand_held

    def _evaluate(self, q, references, with_jacobian: bool, forward: bool = True):
        """Errors δX (24,) at q and, if asked, J = −∂δX/∂q (24, nv); see the module docstring.

        ``forward`` False: the kinematics at q (with the Jacobians if asked) are already in
        ``self.data``.
        """
        stance_id, swing_id, position_des, rotation_des, hand_held = references
        model, data = self.model, self.data
        if forward:
            self._forward(q, with_jacobian)
        frame_ids = (
            stance_id,
            self.frame_ids["waist"],
            swing_id,
            self.frame_ids["left_hand"],
            self.frame_ids["right_hand"],
        )
        homogeneous = np.array([data.oMf[i].homogeneous for i in frame_ids])  # (5, 4, 4)
        rotations = homogeneous[:, :3, :3]  # (5, 3, 3)
        origins = homogeneous[:, :3, 3]  # (5, 3)
        # Reference frame of each of the four blocks: stance (0) or waist (1) for held hands.
        reference = self._reference_index
        reference[2:] = hand_held
        points = origins[1:].copy()  # (4, 3) CoM, swing, hands
        points[0] = data.com[0]
        bodies = rotations[1:]  # (4, 3, 3) waist, swing, hands
        ref_rotation = rotations[reference]  # (4, 3, 3)
        ref_rotation_t = ref_rotation.transpose(0, 2, 1)
        bodies_t = bodies.transpose(0, 2, 1)
        offset = points - origins[reference]  # (4, 3) [m], in {W}
        # Blocks of (6.89): [k, 0] position of point k, [k, 1] orientation of body k.
        errors = self._errors  # (4, 2, 3)
        errors[:, 0] = position_des - (ref_rotation_t @ offset[:, :, None])[:, :, 0]
        error_rotation = (
            bodies_t @ ref_rotation @ rotation_des
        )  # E = R_relᵀ R_des, R_rel = R_refᵀ R
        for k in range(4):
            errors[k, 1] = pin.log3(error_rotation[k])
        if not with_jacobian:
            return errors.reshape(_N_ROWS), None

        frame_jacobians = self._frame_jacobians
        for k, frame_id in enumerate(frame_ids):
            frame_jacobians[k] = pin.getFrameJacobian(model, data, frame_id, _LWA)
        point_jacobians = self._point_jacobians
        point_jacobians[0] = data.Jcom
        point_jacobians[1:] = frame_jacobians[2:, :3]
        ref_linear = frame_jacobians[reference, :3]  # (4, 3, nv)
        ref_angular = frame_jacobians[reference, 3:]  # (4, 3, nv)
        offset_skew = (offset @ _SKEW_GENERATORS).reshape(4, 3, 3)  # [d×]
        jacobian = self._jacobian  # (4, 2, 3, nv)
        jacobian[:, 0] = ref_rotation_t @ (point_jacobians - ref_linear + offset_skew @ ref_angular)
        jlog = self._jlog  # (4, 3, 3)
        for k in range(4):
            jlog[k] = pin.Jlog3(error_rotation[k])
        jacobian[:, 1] = (jlog @ error_rotation.transpose(0, 2, 1) @ bodies_t) @ (
            frame_jacobians[1:, 3:] - ref_angular
        )
        return errors.reshape(_N_ROWS), jacobian.reshape(_N_ROWS, self.nv)

    def _update(self, q, errors, jacobian):
        """One damped, limit-constrained least-squares update of the actuated joints."""
        w = self._weight_rows
        jacobian_weighted = w[:, None] * jacobian[:, _NV_ROOT:]  # (24, na)
        hessian = jacobian_weighted.T @ jacobian_weighted
        hessian[self._diagonal] += self.damping**2
        gradient = jacobian_weighted.T @ (w * errors)
        if self.posture_weight > 0.0:
            projector = _null_space_projector(jacobian_weighted)
            toward_nominal = pin.difference(self.model, q, self.nominal_posture)[_NV_ROOT:]
            hessian += self.posture_weight**2 * projector
            gradient += self.posture_weight**2 * (projector @ toward_nominal)
        q_joints = q[self._limited_q]
        lower = self.lower_limits.copy()
        upper = self.upper_limits.copy()
        lower[self._limited_v] -= q_joints
        upper[self._limited_v] -= q_joints
        step, saturated = _box_qp(hessian, gradient, lower, upper, 4 * self.na + 10)
        self._dq[_NV_ROOT:] = step
        q_new = pin.integrate(self.model, q, self._dq)
        # The QP keeps the limits up to round-off; clip that away.
        q_new[self._limited_q] = np.clip(q_new[self._limited_q], self._clip_lower, self._clip_upper)
        return q_new, saturated, float(np.abs(step).max())

    def _pin_stance(self, q, stance_id, stance_world: pin.SE3) -> np.ndarray:
        """Move the free flyer rigidly so that {F_st} is back at ``stance_world`` (data at q)."""
        correction = stance_world * self.data.oMf[stance_id].inverse()
        root = pin.XYZQUATToSE3(q[:_NQ_ROOT])
        root_new = self._root_placement_inverse * correction * self._root_placement * root
        q = q.copy()
        q[:_NQ_ROOT] = pin.SE3ToXYZQUAT(root_new)
        return q

    # ----------------------------------------------------------------------------- public API
    def errors_and_jacobian(
        self, q, targets: IKTargets, reference_configuration=None
    ) -> tuple[np.ndarray, np.ndarray]:
        """The stacked errors δX (24,) and Jacobian J = −∂δX/∂q (24, nv) of (6.89) at ``q``.

        Held feet and hands (targets ``None``) and world-frame targets take their reference from
        ``reference_configuration`` (default ``q``, where the held errors are then zero), as they
        take it from the input configuration in :meth:`step` and :meth:`solve`. Layout
        :data:`TASK_ROWS`; the six free-flyer columns of J are zero (relative tasks).
        """
        q = self._check_configuration(q)
        reference = (
            q
            if reference_configuration is None
            else self._check_configuration(reference_configuration, "reference_configuration")
        )
        self._forward(reference, with_jacobians=False)
        references = self._references(reference, self._check_targets(targets))
        errors, jacobian = self._evaluate(q, references, with_jacobian=True)
        return errors.copy(), jacobian.copy()

    def step(
        self, q, targets: IKTargets, iterations: int = 2, final_errors: bool = True
    ) -> IKResult:
        """``iterations`` warm-started updates of (6.89) from ``q``: the per-control-step mode.

        With ``final_errors`` False the result's ``errors`` are those at the input of the last
        update instead of at the returned q, which saves one evaluation of the tasks (a control
        loop that only logs them).
        """
        if not isinstance(iterations, (int, np.integer)) or iterations < 1:
            raise ValueError(f"iterations must be a positive integer, got {iterations!r}")
        return self._run(q, targets, int(iterations), tolerance=None, final_errors=final_errors)

    def solve(
        self, q, targets: IKTargets, max_iterations: int = 200, tolerance: float = 1e-9
    ) -> IKResult:
        """Iterate (6.89) from ``q`` until ``max |δX| ≤ tolerance``, the update stalls or
        ``max_iterations`` run out: for setting up initial postures.

        With the posture regulariser on, convergence also needs the last update below
        ``tolerance`` [rad or m], so that the null-space motion toward ``q_nom`` has settled. An
        unreachable target ends when the update stalls (below 1e-12) at the best reachable
        configuration, with ``converged`` False.
        """
        if not isinstance(max_iterations, (int, np.integer)) or max_iterations < 1:
            raise ValueError(f"max_iterations must be a positive integer, got {max_iterations!r}")
        if not (np.isfinite(tolerance) and tolerance > 0.0):
            raise ValueError(f"tolerance must be positive and finite, got {tolerance!r}")
        return self._run(q, targets, int(max_iterations), float(tolerance))

    def _check_targets(self, targets) -> IKTargets:
        if not isinstance(targets, IKTargets):
            raise TypeError(f"targets must be IKTargets, got {type(targets).__name__}")
        return targets

    def _run(
        self, q, targets, iterations: int, tolerance: float | None, final_errors: bool = True
    ) -> IKResult:
        q = self._check_configuration(q)
        targets = self._check_targets(targets)
        # one pass of the kinematics at the input serves the references and the first update
        self._forward(q, with_jacobians=True)
        references = self._references(q, targets)
        stance_id = references[0]
        stance_world = self.data.oMf[stance_id].copy()
        saturated = np.zeros(self.na, dtype=bool)
        done = 0
        errors = last_errors = None
        converged = False
        # With the posture regulariser on, solve() also waits for the null-space motion to settle.
        posture = self.posture_weight > 0.0
        step_size = np.inf
        for _ in range(iterations):
            errors, jacobian = self._evaluate(q, references, with_jacobian=True, forward=done > 0)
            if (
                tolerance is not None
                and np.abs(errors).max() <= tolerance
                and (not posture or step_size <= tolerance)
            ):
                converged = True
                break
            q, saturated, step_size = self._update(q, errors, jacobian)
            done += 1
            last_errors, errors = errors, None
            if tolerance is not None and step_size < _STALL_STEP:
                break
        if errors is None and not final_errors:
            errors = last_errors
            pin.framesForwardKinematics(self.model, self.data, q)  # {F_st} at q, for the pin
        elif errors is None:
            errors, _ = self._evaluate(q, references, with_jacobian=False)
            converged = tolerance is not None and np.abs(errors).max() <= tolerance
        return IKResult(
            q=self._pin_stance(q, stance_id, stance_world),
            errors=errors.copy(),
            iterations=done,
            converged=bool(converged),
            saturated=saturated,
        )


class IKRequest(NamedTuple):
    """One robot's per-period IK problem for :func:`step_batch`: ``ik.step(q, targets,
    iterations, final_errors=False)``."""

    ik: WholeBodyIK
    q: np.ndarray  # (nq,) the warm start, trusted (the controller's own reference)
    targets: IKTargets
    iterations: int


def _batchable(requests) -> bool:
    """Whether the requests share what :func:`step_batch` stacks: the model's sizes, the
    weights, the damping, the posture weight and the number of iterations."""
    first = requests[0]
    ik0 = first.ik
    key = ik0._batch_key
    return all(
        r.iterations == first.iterations
        and r.ik.damping == ik0.damping
        and r.ik.posture_weight == ik0.posture_weight
        and r.ik._batch_key == key
        for r in requests
    )


def step_batch(requests) -> list[IKResult]:
    """The per-period IK of R robots, each request's :meth:`WholeBodyIK.step` with
    ``final_errors`` False, as one pass over (R, …) arrays.

    Per update, Pinocchio runs each robot's kinematics and Jacobians into preallocated (R, …)
    arrays (it has no batched API: a tight loop of compiled calls, with ``log3``/``Jlog3`` per
    task block); the task errors, the stacked Jacobian of (6.89) and the damped least-squares
    normal equations are then computed once for all robots; the LAPACK solves (the null-space
    projector, the box QP) and ``integrate`` stay per robot, as compiled calls. The result of
    each robot is that of its own :meth:`WholeBodyIK.step` bit for bit (``tests/test_robot_ik.py``).
    Requests that do not share sizes, weights and iterations are solved one by one.
    """
    if not requests:
        return []
    if len(requests) == 1 or not _batchable(requests):
        return [
            r.ik._run(r.q, r.targets, r.iterations, tolerance=None, final_errors=False)
            for r in requests
        ]
    iks = [r.ik for r in requests]
    qs = [np.array(r.q, dtype=float) for r in requests]
    references, stance_world = [], []
    for ik, q, request in zip(iks, qs, requests, strict=True):
        ik._forward(q, with_jacobians=True)
        reference = ik._references(q, ik._check_targets(request.targets))
        references.append(reference)
        stance_world.append(ik.data.oMf[reference[0]].copy())
    batch = _IKBatch(iks, references)
    errors = saturated = None
    joint_jacobians = pin.computeJointJacobians
    com_jacobian = pin.jacobianCenterOfMass
    frame_placements = pin.updateFramePlacements
    for k in range(requests[0].iterations):
        if k > 0:  # WholeBodyIK._forward with the Jacobians
            for ik, q in zip(iks, qs, strict=True):
                model, data = ik.model, ik.data
                joint_jacobians(model, data, q)
                com_jacobian(model, data, False)
                frame_placements(model, data)
        errors, jacobian = batch.evaluate()
        qs, saturated = batch.update(qs, errors, jacobian)
    results = []
    for r, (ik, q, reference, world) in enumerate(
        zip(iks, qs, references, stance_world, strict=True)
    ):
        pin.framesForwardKinematics(ik.model, ik.data, q)  # {F_st} at q, for the pin
        results.append(
            IKResult(
                q=ik._pin_stance(q, reference[0], world),
                errors=errors[r].copy(),
                iterations=requests[0].iterations,
                converged=False,
                saturated=saturated[r],
            )
        )
    return results


def _stacked_limits(iks) -> tuple:
    """The IKs' joint limits and clip bounds stacked, (R, na) each (never written to), kept on
    the first IK for the same IKs in the same order (weak references: a batch of IKs that is
    gone is not held)."""
    kept = getattr(iks[0], "_stacked_limits", None)
    if kept is not None and len(kept[0]) == len(iks):
        if all(ref() is ik for ref, ik in zip(kept[0], iks, strict=True)):
            return kept[1]
    limits = tuple(
        np.array([getattr(ik, name) for ik in iks])
        for name in ("lower_limits", "upper_limits", "_clip_lower", "_clip_upper")
    )
    for array in limits:
        array.flags.writeable = False
    iks[0]._stacked_limits = (tuple(weakref.ref(ik) for ik in iks), limits)
    return limits


class _IKBatch:
    """The array half of :func:`step_batch` for R robots whose kinematics are in their IK's
    data: :meth:`WholeBodyIK._evaluate` and :meth:`WholeBodyIK._update` with a leading robot
    axis, the same operations in the same order."""

    def __init__(self, iks: list[WholeBodyIK], references: list) -> None:
        self.iks = iks
        for ik in iks:
            if ik._views_of is not ik.data:  # given data of its own since
                ik._bind_views()
        r, ik0 = len(iks), iks[0]
        nv, na = ik0.nv, ik0.na
        self.rows = np.arange(r)[:, None]
        frames = [
            ik._batch_frames(reference[0], reference[1])
            for ik, reference in zip(iks, references, strict=True)
        ]
        self.frame_ids = [f[0] for f in frames]
        self.position_des = np.array([reference[2] for reference in references])  # (R, 4, 3)
        self.rotation_des = np.array([reference[3] for reference in references])  # (R, 4, 3, 3)
        # reference frame of each of the four blocks: stance (0) or waist (1) for held hands
        self.reference = np.zeros((r, 4), dtype=int)
        self.reference[:, 2:] = [reference[4] for reference in references]
        self.homogeneous = np.empty((r, 5, 4, 4))
        self.com = np.empty((r, 3))
        self.frame_jacobians = np.empty((r, 5, 6, nv))
        self.point_jacobians = np.empty((r, 4, 3, nv))
        self.errors = np.empty((r, 4, 2, 3))
        self.jacobian = np.empty((r, 4, 2, 3, nv))
        self.jlog = np.empty((r, 4, 3, 3))
        self.weights = ik0._weight_rows  # (24,)
        self.damping_sq = ik0.damping**2
        self.posture_sq = ik0.posture_weight**2
        self.diagonal = (slice(None), *np.diag_indices(na))
        # (R, na) each: the limits and the clip bounds, stacked once per set of IKs
        self.lower, self.upper, self.clip_lower, self.clip_upper = _stacked_limits(iks)
        self.limited_q = ik0._limited_q  # the same joints for all (step_batch checks)
        self.limited_v = ik0._limited_v
        self.nv, self.na = nv, na
        # the views each evaluation reads, in the order of the frames' rows
        self.rotation_views = [view for f in frames for view in f[1]]
        self.translation_views = [view for f in frames for view in f[2]]
        self.jacobian_views = [ik._data_views[0] for ik in iks]
        self.com_views = [ik._data_views[1] for ik in iks]
        self.com_jacobian_views = [ik._data_views[2] for ik in iks]
        # (R, 5, 1, nv): the columns where a frame's Jacobian is zero (outside its support)
        self.unsupported = np.array([f[3] for f in frames])[:, :, None, :]

    def evaluate(self) -> tuple[np.ndarray, np.ndarray]:
        """Errors (R, 24) and Jacobians (R, 24, nv) at each robot's kinematics.

        The frames' placements, the joint Jacobians and the CoM are read through the IKs'
        views of their data, each field of all robots gathered by one ``np.array``. The frame
        Jacobians are ``pin.getFrameJacobian(…, LOCAL_WORLD_ALIGNED)`` computed for all robots
        at once: on the frame's supporting columns of the joint Jacobians ``J`` ({W}), the
        angular rows as they are and the linear ones ``J_v − p × J_ω`` (Pinocchio's
        ``translateJointJacobian``, the same products in the same order), zero elsewhere."""
        r = len(self.iks)
        homogeneous, com = self.homogeneous, self.com
        homogeneous[:, :, :3, :3] = np.array(self.rotation_views).reshape(r, 5, 3, 3)
        homogeneous[:, :, :3, 3] = np.array(self.translation_views).reshape(r, 5, 3)
        com[:] = self.com_views
        self.point_jacobians[:, 0] = self.com_jacobian_views
        joint = np.array(self.jacobian_views)[:, None]  # (R, 1, 6, nv)
        frame_jacobians = self.frame_jacobians
        p = homogeneous[:, :, :3, 3, None]  # (R, 5, 3, 1) frame origins
        w = joint[:, :, 3:]  # (R, 1, 3, nv)
        frame_jacobians[:, :, 0] = joint[:, :, 0] - (
            p[:, :, 1] * w[:, :, 2] - p[:, :, 2] * w[:, :, 1]
        )
        frame_jacobians[:, :, 1] = joint[:, :, 1] - (
            p[:, :, 2] * w[:, :, 0] - p[:, :, 0] * w[:, :, 2]
        )
        frame_jacobians[:, :, 2] = joint[:, :, 2] - (
            p[:, :, 0] * w[:, :, 1] - p[:, :, 1] * w[:, :, 0]
        )
        frame_jacobians[:, :, 3:] = w
        np.copyto(frame_jacobians, 0.0, where=self.unsupported)
        rows, reference = self.rows, self.reference
        rotations = homogeneous[:, :, :3, :3]  # (R, 5, 3, 3)
        origins = homogeneous[:, :, :3, 3]  # (R, 5, 3)
        points = origins[:, 1:].copy()  # (R, 4, 3) CoM, swing, hands
        points[:, 0] = com
        bodies = rotations[:, 1:]  # (R, 4, 3, 3) waist, swing, hands
        ref_rotation = rotations[rows, reference]  # (R, 4, 3, 3)
        ref_rotation_t = ref_rotation.transpose(0, 1, 3, 2)
        bodies_t = bodies.transpose(0, 1, 3, 2)
        offset = points - origins[rows, reference]  # (R, 4, 3) [m], in {W}
        errors = self.errors
        errors[:, :, 0] = self.position_des - (ref_rotation_t @ offset[..., None])[..., 0]
        error_rotation = bodies_t @ ref_rotation @ self.rotation_des
        flat = error_rotation.reshape(-1, 3, 3)
        errors[:, :, 1] = np.array([pin.log3(e) for e in flat]).reshape(r, 4, 3)
        jlog = np.array([pin.Jlog3(e) for e in flat]).reshape(r, 4, 3, 3)
        point_jacobians = self.point_jacobians
        point_jacobians[:, 1:] = frame_jacobians[:, 2:, :3]
        ref_linear = frame_jacobians[rows, reference, :3]  # (R, 4, 3, nv)
        ref_angular = frame_jacobians[rows, reference, 3:]  # (R, 4, 3, nv)
        offset_skew = (offset @ _SKEW_GENERATORS).reshape(*offset.shape[:2], 3, 3)
        jacobian = self.jacobian
        jacobian[:, :, 0] = ref_rotation_t @ (
            point_jacobians - ref_linear + offset_skew @ ref_angular
        )
        jacobian[:, :, 1] = (jlog @ error_rotation.transpose(0, 1, 3, 2) @ bodies_t) @ (
            frame_jacobians[:, 1:, 3:] - ref_angular
        )
        return errors.reshape(r, _N_ROWS), jacobian.reshape(r, _N_ROWS, -1)

    def update(self, qs, errors, jacobian):
        """One damped, limit-constrained least-squares update of every robot's actuated
        joints: the new configurations (a list) and the saturation masks (R, na)."""
        w = self.weights
        jacobian_weighted = w[:, None] * jacobian[:, :, _NV_ROOT:]  # (R, 24, na)
        weighted_t = jacobian_weighted.transpose(0, 2, 1)
        hessian = weighted_t @ jacobian_weighted
        hessian[self.diagonal] += self.damping_sq
        gradient = (weighted_t @ (w * errors)[:, :, None])[:, :, 0]
        q = np.array(qs)  # (R, nq)
        lower, upper = self.lower.copy(), self.upper.copy()
        if self.posture_sq > 0.0:
            for r, ik in enumerate(self.iks):
                projector = _null_space_projector(jacobian_weighted[r])
                toward_nominal = pin.difference(ik.model, q[r], ik.nominal_posture)[_NV_ROOT:]
                hessian[r] += self.posture_sq * projector
                gradient[r] += self.posture_sq * (projector @ toward_nominal)
        q_joints = q[:, self.limited_q]
        lower[:, self.limited_v] -= q_joints
        upper[:, self.limited_v] -= q_joints
        # _box_qp of every robot: its usual case (no bound active at 0, the unconstrained step
        # feasible) checked for all at once, the active set per robot where it is not
        at_lower = lower >= 0.0
        at_upper = upper <= 0.0
        unconstrained = ~(at_lower.any(axis=1) | at_upper.any(axis=1))
        steps = np.zeros((len(qs), self.nv))
        joint_steps = steps[:, _NV_ROOT:]
        for r in np.flatnonzero(unconstrained):
            joint_steps[r] = _solve_spd(hessian[r], gradient[r])
        feasible = (
            unconstrained & (joint_steps > lower).all(axis=1) & (joint_steps < upper).all(axis=1)
        )
        saturated = at_lower.copy()
        max_iterations = 4 * self.na + 10
        for r in np.flatnonzero(~feasible):
            joint_steps[r], saturated[r] = _box_qp_active_set(
                hessian[r],
                gradient[r],
                lower[r],
                upper[r],
                at_lower[r],
                at_upper[r],
                max_iterations,
            )
        out = np.empty_like(q)
        for r, ik in enumerate(self.iks):
            out[r] = pin.integrate(ik.model, q[r], steps[r])
        # the QP keeps the limits up to round-off; clip that away (all robots at once)
        limited = self.limited_q
        out[:, limited] = np.clip(out[:, limited], self.clip_lower, self.clip_upper)
        return list(out), saturated
