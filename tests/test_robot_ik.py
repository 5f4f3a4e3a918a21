"""Tests of coop_envs.robot.ik: the whole-body IK of (6.89)."""

from __future__ import annotations

import copy

import numpy as np
import pinocchio as pin
import pytest
from scipy.optimize import least_squares, lsq_linear

from coop_envs._validation import ShapeError
from coop_envs.robot.ik import (
    TASK_ROWS,
    FrameNotFoundError,
    IKRequest,
    IKTargets,
    IKWeights,
    Pose,
    UnsupportedModelError,
    WholeBodyIK,
    _box_qp,
    _null_space_projector,
    step_batch,
)
from coop_envs.spatial import InvalidRotationError, pose_error, so3_exp

FRAMES = {
    "left_sole": "l_sole",
    "right_sole": "r_sole",
    "left_hand": "l_grasp",
    "right_hand": "r_grasp",
    "waist": "waist",
}
SOLE = {"left": "l_sole", "right": "r_sole"}
OTHER = {"left": "right", "right": "left"}
# Upper limit of the elbows [rad]: the arms cannot straighten, so a far target saturates them.
ELBOW_UPPER = -0.1


def _chain(joints, inner: str) -> str:
    """One body per joint, nested; ``joints`` lists (name, axis, lower, upper, body position),
    with ``lower = None`` for an unlimited joint."""
    xml = inner
    for name, axis, lower, upper, pos in reversed(joints):
        limits = 'limited="false"' if lower is None else f'range="{lower} {upper}"'
        xml = (
            f'<body name="{name}_link" pos="{pos}"><joint name="{name}" axis="{axis}" {limits}/>'
            f'<geom size="0.03" fromto="0 0 0 0 0 -0.05" mass="0.5"/>{xml}</body>'
        )
    return xml


def humanoid_mjcf(ball_head: bool = False) -> str:
    """An HRP-2-proportioned humanoid (docs/design.md): 6-DoF legs, chest 2, head 2, 7-DoF arms.

    ``ball_head`` replaces the head's two hinges by a ball joint (nq 4, nv 3) and makes the
    chest yaw unlimited, to exercise joints without a box limit.
    """
    legs = arms = ""
    for side, sign in (("l", 1.0), ("r", -1.0)):
        foot = (
            '<geom type="box" size="0.108 0.069 0.01" pos="0.02 0 -0.095" mass="1"/>'
            f'<site name="{side}_sole" pos="0 0 -0.105"/>'
        )
        legs += _chain(
            [
                (f"{side}_hip_yaw", "0 0 1", -0.5, 0.5, f"0 {0.095 * sign} -0.05"),
                (f"{side}_hip_roll", "1 0 0", -0.5, 0.5, "0 0 0"),
                (f"{side}_hip_pitch", "0 1 0", -2.1, 0.7, "0 0 0"),
                (f"{side}_knee", "0 1 0", 0.0, 2.6, "0 0 -0.3"),
                (f"{side}_ankle_pitch", "0 1 0", -1.3, 0.7, "0 0 -0.3"),
                (f"{side}_ankle_roll", "1 0 0", -0.5, 0.5, "0 0 0"),
            ],
            foot,
        )
        arms += _chain(
            [
                (f"{side}_shoulder_pitch", "0 1 0", -3.1, 1.0, f"0.008 {0.25 * sign} 0.181"),
                (f"{side}_shoulder_roll", "1 0 0", -1.6, 1.6, "0 0 0"),
                (f"{side}_shoulder_yaw", "0 0 1", -1.6, 1.6, "0 0 0"),
                (f"{side}_elbow", "0 1 0", -2.4, ELBOW_UPPER, "0 0 -0.25"),
                (f"{side}_wrist_yaw", "0 0 1", -1.6, 1.6, "0 0 -0.25"),
                (f"{side}_wrist_pitch", "0 1 0", -1.6, 1.6, "0 0 0"),
                (f"{side}_wrist_roll", "1 0 0", -1.6, 1.6, "0 0 0"),
            ],
            f'<site name="{side}_grasp" pos="0 0 -0.09"/>',
        )
    head = _chain(
        [
            ("head_yaw", "0 0 1", -0.78, 0.78, "0 0 0.3"),
            ("head_pitch", "0 1 0", -0.5, 0.78, "0 0 0"),
        ],
        "",
    )
    if ball_head:
        head = (
            '<body name="head" pos="0 0 0.3"><joint name="neck" type="ball" limited="false"/>'
            '<geom type="sphere" size="0.08" pos="0 0 0.1" mass="1.4"/></body>'
        )
    torso = _chain(
        [
            (
                "chest_yaw",
                "0 0 1",
                *((None, None) if ball_head else (-0.78, 0.78)),
                "0.032 0 0.348",
            ),
            ("chest_pitch", "0 1 0", -0.087, 1.05, "0 0 0"),
        ],
        '<geom type="box" size="0.1 0.15 0.15" pos="0 0 0.15" mass="12"/>' + head + arms,
    )
    return (
        '<mujoco model="ik_test_humanoid"><compiler angle="radian"/>'
        '<default><joint limited="true"/><geom type="capsule"/></default>'
        '<worldbody><body name="waist" pos="0 0 0.75"><freejoint name="root"/>'
        f'<geom type="box" size="0.08 0.12 0.06" mass="15"/>{legs}{torso}</body></worldbody>'
        "</mujoco>"
    )


@pytest.fixture(scope="module")
def model(tmp_path_factory) -> pin.Model:
    path = tmp_path_factory.mktemp("mjcf") / "humanoid.xml"
    path.write_text(humanoid_mjcf())
    return pin.buildModelFromMJCFAndRootJoint(str(path), pin.JointModelFreeFlyer(), "root_joint")


def _set(model, q, values: dict[str, float]) -> np.ndarray:
    q = q.copy()
    for name, value in values.items():
        q[model.joints[model.getJointId(name)].idx_q] = value
    return q


@pytest.fixture(scope="module")
def half_sitting(model) -> np.ndarray:
    """Knees bent as HRP-2's half-sitting posture (docs/design.md), arms forward, elbows bent."""
    values = {}
    for side in "lr":
        values |= {
            f"{side}_hip_pitch": -0.45,
            f"{side}_knee": 0.87,
            f"{side}_ankle_pitch": -0.42,
            f"{side}_shoulder_pitch": -0.5,
            f"{side}_elbow": -1.2,
        }
    q = _set(model, pin.neutral(model), values)
    # A generic base pose, so that no test relies on {W} coinciding with the waist.
    q[:7] = pin.SE3ToXYZQUAT(pin.SE3(so3_exp([0.02, -0.03, 0.4]), np.array([0.3, -0.2, 0.8])))
    return q


@pytest.fixture(scope="module")
def ik(model) -> WholeBodyIK:
    return WholeBodyIK(model, **FRAMES)


def _placements(model, q) -> pin.Data:
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    pin.centerOfMass(model, data, q)
    return data


def _frame(model, data, name) -> pin.SE3:
    return data.oMf[model.getFrameId(name)]


def _targets_at(model, q, stance, *, hands=True, swing=True) -> IKTargets:
    """The IK targets that configuration ``q`` reaches exactly, in {F_st}."""
    data = _placements(model, q)
    stance_frame = _frame(model, data, SOLE[stance])
    relative = {name: stance_frame.actInv(_frame(model, data, name)) for name in FRAMES.values()}
    return IKTargets(
        stance=stance,
        com_position=stance_frame.actInv(data.com[0]),
        waist_rotation=relative["waist"].rotation,
        swing_foot=Pose.from_se3(relative[SOLE[OTHER[stance]]]) if swing else None,
        left_hand=Pose.from_se3(relative["l_grasp"]) if hands else None,
        right_hand=Pose.from_se3(relative["r_grasp"]) if hands else None,
    )


def _perturbed(model, q, rng, scale) -> np.ndarray:
    """``q`` with its actuated joints moved randomly by up to ``scale`` [rad], within limits."""
    q = q.copy()
    q[7:] = np.clip(
        q[7:] + rng.uniform(-scale, scale, model.nq - 7),
        model.lowerPositionLimit[7:] + 0.05,
        model.upperPositionLimit[7:] - 0.05,
    )
    return q


def _random_pose(rng, centre, spread) -> Pose:
    return Pose(centre + rng.uniform(-spread, spread, 3), so3_exp(rng.uniform(-0.6, 0.6, 3)))


# ---------------------------------------------------------------------------------- Jacobian
@pytest.mark.parametrize("stance", ["left", "right"])
@pytest.mark.parametrize("hands", [True, False])
def test_stacked_jacobian_matches_central_differences(model, ik, half_sitting, stance, hands):
    rng = np.random.default_rng(1 if hands else 2)
    q_reference = half_sitting
    q = _perturbed(model, half_sitting, rng, 0.3)
    q[:7] = pin.SE3ToXYZQUAT(pin.SE3(so3_exp(rng.normal(size=3)), rng.normal(size=3)))
    # Targets far from q, so that the rotation errors are large and Jlog(E) ≠ I matters.
    targets = IKTargets(
        stance=stance,
        com_position=rng.normal(size=3),
        waist_rotation=so3_exp(rng.uniform(-1.0, 1.0, 3)),
        swing_foot=_random_pose(rng, np.zeros(3), 0.5),
        left_hand=_random_pose(rng, np.zeros(3), 0.5) if hands else None,
        right_hand=_random_pose(rng, np.zeros(3), 0.5) if hands else None,
    )
    errors, jacobian = ik.errors_and_jacobian(q, targets, q_reference)
    assert jacobian.shape == (24, model.nv)
    assert np.abs(errors[12:]).max() > 0.2  # the held hands' rows, too, are away from zero
    h = 1e-6
    finite_differences = np.empty_like(jacobian)
    for i in range(model.nv):
        dv = np.zeros(model.nv)
        dv[i] = h
        plus, _ = ik.errors_and_jacobian(pin.integrate(model, q, dv), targets, q_reference)
        minus, _ = ik.errors_and_jacobian(pin.integrate(model, q, -dv), targets, q_reference)
        finite_differences[:, i] = -(plus - minus) / (2.0 * h)  # J = −∂δX/∂q
    np.testing.assert_allclose(jacobian, finite_differences, atol=2e-8)
    # Relative to {F_st}, a rigid motion of the whole robot changes nothing.
    np.testing.assert_allclose(jacobian[:, :6], 0.0, atol=1e-12)


def test_errors_follow_the_pose_error_convention_in_the_stance_frame(model, ik, half_sitting):
    rng = np.random.default_rng(3)
    targets = IKTargets(
        stance="right",
        com_position=np.array([0.05, 0.1, 0.7]),
        waist_rotation=so3_exp([0.1, -0.2, 0.3]),
        swing_foot=_random_pose(rng, np.array([0.1, 0.2, 0.05]), 0.05),
        left_hand=_random_pose(rng, np.array([0.4, 0.3, 1.0]), 0.1),
        right_hand=_random_pose(rng, np.array([0.4, -0.1, 1.0]), 0.1),
    )
    errors, _ = ik.errors_and_jacobian(half_sitting, targets)
    data = _placements(model, half_sitting)
    stance = _frame(model, data, "r_sole")
    com = stance.actInv(data.com[0])
    waist = stance.actInv(_frame(model, data, "waist")).rotation
    np.testing.assert_allclose(errors[TASK_ROWS["com"]], targets.com_position - com, atol=1e-14)
    np.testing.assert_allclose(
        errors[TASK_ROWS["waist"]],
        pose_error(com, waist, com, targets.waist_rotation)[3:],
        atol=1e-12,
    )
    for row, name, pose in (
        ("swing_foot", "l_sole", targets.swing_foot),
        ("left_hand", "l_grasp", targets.left_hand),
        ("right_hand", "r_grasp", targets.right_hand),
    ):
        current = stance.actInv(_frame(model, data, name))
        expected = pose_error(current.translation, current.rotation, pose.position, pose.rotation)
        np.testing.assert_allclose(errors[TASK_ROWS[row]], expected, atol=1e-12)


# ---------------------------------------------------------------------------------- solving
@pytest.mark.parametrize("stance", ["left", "right"])
def test_solve_reaches_reachable_targets_and_pins_the_stance_foot(model, ik, half_sitting, stance):
    rng = np.random.default_rng(4 if stance == "left" else 5)
    goal = _perturbed(model, half_sitting, rng, 0.25)
    targets = _targets_at(model, goal, stance)
    assert np.abs(ik.errors_and_jacobian(half_sitting, targets)[0]).max() > 0.05
    result = ik.solve(half_sitting, targets, tolerance=1e-9)
    assert result.converged
    assert result.max_error <= 1e-9
    assert result.iterations < 50
    # The errors reported are those of the returned configuration.
    np.testing.assert_allclose(
        ik.errors_and_jacobian(result.q, targets)[0], result.errors, rtol=0, atol=1e-14
    )
    before = _frame(model, _placements(model, half_sitting), SOLE[stance])
    after = _frame(model, _placements(model, result.q), SOLE[stance])
    np.testing.assert_allclose(after.homogeneous, before.homogeneous, atol=1e-12)
    assert abs(np.linalg.norm(result.q[3:7]) - 1.0) < 1e-12
    # The base moved: the free flyer was solved for, not frozen.
    assert np.linalg.norm(result.q[:3] - half_sitting[:3]) > 1e-3


def test_swapping_stance_feet_walks_a_step_each_side(model, ik, half_sitting):
    """Left stance moves the right foot forward, then right stance moves the left foot."""
    q = half_sitting
    for stance, step_length in (("left", 0.1), ("right", 0.2), ("left", 0.1)):
        data = _placements(model, q)
        stance_before = _frame(model, data, SOLE[stance]).copy()
        targets = _targets_at(model, q, stance)
        swing = targets.swing_foot
        targets = IKTargets(
            stance=stance,
            com_position=targets.com_position + np.array([step_length / 2, 0.0, 0.0]),
            waist_rotation=targets.waist_rotation,
            swing_foot=Pose(swing.position + np.array([step_length, 0.0, 0.02]), swing.rotation),
            left_hand=targets.left_hand,
            right_hand=targets.right_hand,
        )
        result = ik.solve(q, targets, tolerance=1e-9)
        assert result.converged
        stance_after = _frame(model, _placements(model, result.q), SOLE[stance])
        np.testing.assert_allclose(stance_after.homogeneous, stance_before.homogeneous, atol=1e-12)
        q = result.q
    data = _placements(model, q)
    left, right = _frame(model, data, "l_sole"), _frame(model, data, "r_sole")
    start = _placements(model, half_sitting)
    left0, right0 = _frame(model, start, "l_sole"), _frame(model, start, "r_sole")
    # Left foot stepped 0.2 m, right foot 0.1 + 0.1 m, both along the stance foot's x, 0.02 up
    # at each step: relative to each other the feet are where they started but 0.02 m apart in z.
    np.testing.assert_allclose(left0.actInv(left).translation, [0.2, 0.0, 0.02], atol=1e-9)
    np.testing.assert_allclose(right0.actInv(right).translation, [0.2, 0.0, 0.04], atol=1e-9)


def test_double_support_holds_both_feet(model, ik, half_sitting):
    data = _placements(model, half_sitting)
    feet_before = [_frame(model, data, name).copy() for name in ("l_sole", "r_sole")]
    targets = _targets_at(model, half_sitting, "left", swing=False)
    assert targets.double_support
    # Shift the CoM 6 cm toward the right foot and lower it 3 cm.
    targets = IKTargets(
        stance="left",
        com_position=targets.com_position + np.array([0.0, -0.06, -0.03]),
        waist_rotation=targets.waist_rotation,
        left_hand=targets.left_hand,
        right_hand=targets.right_hand,
    )
    result = ik.solve(half_sitting, targets, tolerance=1e-10)
    assert result.converged
    data = _placements(model, result.q)
    for name, before in zip(("l_sole", "r_sole"), feet_before, strict=True):
        np.testing.assert_allclose(
            _frame(model, data, name).homogeneous, before.homogeneous, atol=1e-9
        )
    com_moved = _frame(model, data, "l_sole").actInv(data.com[0])
    np.testing.assert_allclose(com_moved, targets.com_position, atol=1e-10)


def test_hands_without_targets_are_held_relative_to_the_waist(model, ik, half_sitting):
    targets = _targets_at(model, half_sitting, "right", hands=False)
    targets = IKTargets(
        stance="right",
        com_position=targets.com_position + np.array([0.03, 0.05, -0.04]),
        waist_rotation=so3_exp([0.0, 0.1, 0.15]) @ targets.waist_rotation,
        swing_foot=targets.swing_foot,
    )
    result = ik.solve(half_sitting, targets, tolerance=1e-10)
    assert result.converged
    before, after = _placements(model, half_sitting), _placements(model, result.q)
    for hand in ("l_grasp", "r_grasp"):
        held = _frame(model, before, "waist").actInv(_frame(model, before, hand))
        now = _frame(model, after, "waist").actInv(_frame(model, after, hand))
        np.testing.assert_allclose(now.homogeneous, held.homogeneous, atol=1e-9)


def test_world_frame_targets_give_the_same_solution(model, ik, half_sitting):
    rng = np.random.default_rng(6)
    targets = _targets_at(model, _perturbed(model, half_sitting, rng, 0.2), "left")
    stance = _frame(model, _placements(model, half_sitting), "l_sole")

    def to_world(pose):
        world = stance * pin.SE3(pose.rotation, pose.position)
        return Pose(world.translation, world.rotation)

    world = IKTargets(
        stance="left",
        com_position=stance.act(targets.com_position),
        waist_rotation=stance.rotation @ targets.waist_rotation,
        swing_foot=to_world(targets.swing_foot),
        left_hand=to_world(targets.left_hand),
        right_hand=to_world(targets.right_hand),
        frame="world",
    )
    expected = ik.step(half_sitting, targets, iterations=3)
    got = ik.step(half_sitting, world, iterations=3)
    np.testing.assert_allclose(got.q, expected.q, atol=1e-12)
    np.testing.assert_allclose(got.errors, expected.errors, atol=1e-12)


def test_two_warm_started_iterations_track_a_control_step(model, ik, half_sitting):
    """A 5 ms step of the references (CoM 0.5 mm, swing foot 2 mm, hands 1 mm): two
    Gauss–Newton iterations leave an error far below it, as in the walking feasibility study of
    docs/design.md."""
    targets = _targets_at(model, half_sitting, "left")
    offset = np.array([0.0005, -0.0003, 0.0002])
    moved = IKTargets(
        stance="left",
        com_position=targets.com_position + offset,
        waist_rotation=so3_exp([0.0, 0.0, 0.001]) @ targets.waist_rotation,
        swing_foot=Pose(targets.swing_foot.position + 4 * offset, targets.swing_foot.rotation),
        left_hand=Pose(targets.left_hand.position + 2 * offset, targets.left_hand.rotation),
        right_hand=Pose(targets.right_hand.position - 2 * offset, targets.right_hand.rotation),
    )
    initial = np.abs(ik.errors_and_jacobian(half_sitting, moved)[0]).max()
    one = ik.step(half_sitting, moved, iterations=1)
    two = ik.step(half_sitting, moved, iterations=2)
    assert one.iterations == 1 and two.iterations == 2 and not two.converged
    assert initial == pytest.approx(0.002)
    # The damping λ = 1e-2 caps the contraction per iteration in the weak directions.
    assert one.max_error < 2e-2 * initial
    assert two.max_error < 2e-4 * initial


def test_posture_regulariser_acts_in_the_null_space(model, half_sitting):
    nominal = half_sitting.copy()
    plain = WholeBodyIK(model, **FRAMES)
    regulated = WholeBodyIK(model, **FRAMES, nominal_posture=nominal, posture_weight=0.3)
    rng = np.random.default_rng(7)
    start = _perturbed(model, half_sitting, rng, 0.3)
    targets = _targets_at(model, _perturbed(model, half_sitting, rng, 0.1), "left")
    free = plain.solve(start, targets, tolerance=1e-9)
    held = regulated.solve(start, targets, max_iterations=500, tolerance=1e-9)
    # The tasks are met exactly either way: the regulariser does not bias the fixed point.
    assert free.converged and held.converged
    # ... the posture is stationary in the null space of the tasks: N (q_nom ⊖ q) = 0 ...
    _, jacobian = regulated.errors_and_jacobian(held.q, targets)
    _, singular, vt = np.linalg.svd(jacobian[:, 6:])
    null_basis = vt[np.sum(singular > 1e-10) :]
    assert null_basis.shape[0] == 6  # 30 joints, 24 independent task rows
    toward_nominal = pin.difference(model, held.q, nominal)[6:]
    assert np.abs(null_basis @ toward_nominal).max() < 1e-7
    assert np.abs(null_basis @ pin.difference(model, free.q, nominal)[6:]).max() > 1e-2
    # ... so the redundant DoFs end up nearer the nominal posture.
    distance_free = np.linalg.norm(pin.difference(model, free.q, nominal)[6:])
    distance_held = np.linalg.norm(toward_nominal)
    assert distance_held < distance_free


# ---------------------------------------------------------------------------------- limits
def _reaching_targets(model, q, distance) -> IKTargets:
    """The targets that ``q`` meets, but the left hand ``distance`` from its shoulder [m], on the
    line from the shoulder through the hand (the arm's reach is below 0.59 m)."""
    data = _placements(model, q)
    shoulder = data.oMi[model.getJointId("l_shoulder_pitch")].translation
    hand = _frame(model, data, "l_grasp").translation
    direction = (hand - shoulder) / np.linalg.norm(hand - shoulder)
    stance = _frame(model, data, "l_sole")
    targets = _targets_at(model, q, "left")
    return IKTargets(
        stance="left",
        com_position=targets.com_position,
        waist_rotation=targets.waist_rotation,
        swing_foot=targets.swing_foot,
        left_hand=Pose(stance.actInv(shoulder + distance * direction), targets.left_hand.rotation),
        right_hand=targets.right_hand,
    )


def test_out_of_reach_target_respects_limits_and_is_the_best_reachable(model, half_sitting):
    weights = IKWeights(com=10.0, waist=10.0, swing_foot=10.0)
    ik = WholeBodyIK(model, **FRAMES, weights=weights, damping=1e-3)
    targets = _reaching_targets(model, half_sitting, 1.0)
    result = ik.solve(half_sitting, targets, max_iterations=400, tolerance=1e-9)
    assert not result.converged
    assert result.iterations < 400  # stalled at the best reachable configuration
    lower, upper = model.lowerPositionLimit[7:], model.upperPositionLimit[7:]
    assert np.all(result.q[7:] >= lower) and np.all(result.q[7:] <= upper)
    elbow = model.joints[model.getJointId("l_elbow")].idx_q
    assert result.q[elbow] == ELBOW_UPPER  # the arm stretched as far as it goes
    assert result.saturated[elbow - 7]
    # Best reachable: a KKT point of min ½‖W δX‖² under the limits (∂δX/∂q = −J).
    w = weights.rows()
    errors, jacobian = ik.errors_and_jacobian(result.q, targets)
    gradient = -jacobian[:, 6:].T @ (w**2 * errors)
    at_lower = result.q[7:] <= lower
    at_upper = result.q[7:] >= upper
    free = ~(at_lower | at_upper)
    np.testing.assert_array_equal(at_lower | at_upper, result.saturated)
    assert np.abs(gradient[free]).max() < 1e-10
    assert np.all(gradient[at_lower] > 0.0) and np.all(gradient[at_upper] < 0.0)

    # ... and no worse than an independent bounded least-squares solver from the same start.
    def joints_to_q(joints):
        return np.concatenate([half_sitting[:7], joints])

    reference = least_squares(
        lambda joints: w * ik.errors_and_jacobian(joints_to_q(joints), targets)[0],
        half_sitting[7:],
        jac=lambda joints: (
            -w[:, None] * ik.errors_and_jacobian(joints_to_q(joints), targets)[1][:, 6:]
        ),
        bounds=(lower, upper),
        xtol=1e-15,
        ftol=1e-15,
        gtol=1e-15,
    )
    cost = 0.5 * np.sum((w * result.errors) ** 2)
    assert cost <= reference.cost + 1e-12


def test_start_outside_the_limits_is_brought_back_inside(model, ik, half_sitting):
    knee = model.joints[model.getJointId("r_knee")].idx_q
    start = half_sitting.copy()
    start[knee] = -0.2  # below the knee's lower limit 0
    result = ik.step(start, _targets_at(model, half_sitting, "left"), iterations=1)
    assert result.q[knee] >= 0.0
    assert np.all(result.q[7:] >= model.lowerPositionLimit[7:])
    assert np.all(result.q[7:] <= model.upperPositionLimit[7:])


def test_joints_without_box_limits_are_integrated_on_their_manifold(tmp_path):
    """A ball-jointed head (nq 4, nv 3) and an unlimited chest yaw: no box limit, exact FD."""
    path = tmp_path / "ball_head.xml"
    path.write_text(humanoid_mjcf(ball_head=True))
    model = pin.buildModelFromMJCFAndRootJoint(str(path), pin.JointModelFreeFlyer(), "root_joint")
    assert (model.nq, model.nv) == (39, 37)  # free-flyer and ball quaternions
    ik = WholeBodyIK(model, **FRAMES)
    neck = model.joints[model.getJointId("neck")]
    chest_yaw = model.joints[model.getJointId("chest_yaw")]
    unlimited = np.flatnonzero(np.isinf(ik.lower_limits) & np.isinf(ik.upper_limits))
    expected = [chest_yaw.idx_v - 6, *range(neck.idx_v - 6, neck.idx_v - 3)]
    np.testing.assert_array_equal(unlimited, expected)

    rng = np.random.default_rng(8)
    values = {f"{s}_{j}": v for s in "lr" for j, v in (("knee", 0.87), ("elbow", -1.2))}
    start = _set(model, pin.neutral(model), values)
    goal = pin.integrate(model, start, np.concatenate([np.zeros(6), rng.uniform(-0.2, 0.2, 31)]))
    goal[7:] = np.clip(goal[7:], model.lowerPositionLimit[7:], model.upperPositionLimit[7:])
    targets = _targets_at(model, goal, "right")
    _, jacobian = ik.errors_and_jacobian(start, targets)
    h = 1e-6
    for i in (neck.idx_v, neck.idx_v + 2, chest_yaw.idx_v, 20):
        dv = np.zeros(model.nv)
        dv[i] = h
        plus, _ = ik.errors_and_jacobian(pin.integrate(model, start, dv), targets, start)
        minus, _ = ik.errors_and_jacobian(pin.integrate(model, start, -dv), targets, start)
        np.testing.assert_allclose(jacobian[:, i], -(plus - minus) / (2 * h), atol=2e-8)
    result = ik.solve(start, targets, tolerance=1e-9)
    assert result.converged
    neck_quaternion = result.q[neck.idx_q : neck.idx_q + 4]
    assert abs(np.linalg.norm(neck_quaternion) - 1.0) < 1e-12


@pytest.mark.parametrize("seed", range(8))
def test_box_qp_matches_scipy_bounded_least_squares(seed):
    """½‖Ax − b‖² + ½λ²‖x‖² under random boxes, some of which exclude x = 0 (start outside)."""
    rng = np.random.default_rng(seed)
    a = rng.normal(size=(12, 10))
    b = 3.0 * rng.normal(size=12)
    damping = 0.1
    lower = rng.uniform(-1.0, 0.2, 10)
    upper = lower + rng.uniform(0.05, 1.5, 10)
    x, at_bound = _box_qp(a.T @ a + damping**2 * np.eye(10), a.T @ b, lower, upper, 50)
    stacked = np.vstack([a, damping * np.eye(10)])
    reference = lsq_linear(stacked, np.concatenate([b, np.zeros(10)]), (lower, upper), tol=1e-14)
    np.testing.assert_allclose(x, reference.x, atol=1e-9)
    assert np.all(x >= lower) and np.all(x <= upper)
    np.testing.assert_array_equal(at_bound, (x == lower) | (x == upper))
    assert at_bound.any()


def test_null_space_projector_full_rank_and_rank_deficient():
    rng = np.random.default_rng(9)
    full = rng.normal(size=(4, 7))
    deficient = np.vstack([full[:3], full[0] + full[1]])  # rank 3
    for jacobian, rank in ((full, 4), (deficient, 3)):
        projector = _null_space_projector(jacobian)
        np.testing.assert_allclose(jacobian @ projector, 0.0, atol=1e-12)
        np.testing.assert_allclose(projector @ projector, projector, atol=1e-12)
        np.testing.assert_allclose(projector, projector.T, atol=1e-12)
        assert np.trace(projector) == pytest.approx(7 - rank)


# ---------------------------------------------------------------------------------- bad input
def test_unknown_frame_names_are_reported_with_a_suggestion(model):
    with pytest.raises(FrameNotFoundError) as info:
        WholeBodyIK(model, **(FRAMES | {"left_hand": "l_grip"}))
    assert str(info.value) == (
        f"left_hand frame 'l_grip' is not a frame of the model ({model.nframes} frames); "
        "did you mean 'l_grasp', 'r_grasp'?"
    )
    with pytest.raises(FrameNotFoundError) as info:
        WholeBodyIK(model, **(FRAMES | {"waist": "zzzz"}))
    assert str(info.value) == (
        f"waist frame 'zzzz' is not a frame of the model ({model.nframes} frames); no similar name"
    )


def test_the_same_frame_twice_is_rejected(model):
    with pytest.raises(ValueError) as info:
        WholeBodyIK(model, **(FRAMES | {"right_sole": "l_sole"}))
    assert str(info.value) == (
        "left_sole and right_sole must be different frames, both are 'l_sole'"
    )


def test_a_model_without_free_flyer_is_rejected():
    with pytest.raises(UnsupportedModelError) as info:
        WholeBodyIK(pin.buildSampleModelManipulator(), **FRAMES)
    assert str(info.value) == (
        "the model's first joint must be a free flyer (build it with pin.JointModelFreeFlyer() "
        "as root joint), got JointModelRX"
    )


def test_bad_configurations_raise(model, ik, half_sitting):
    targets = _targets_at(model, half_sitting, "left")
    with pytest.raises(ShapeError) as info:
        ik.step(half_sitting[:-1], targets)
    assert str(info.value) == f"q must have shape ({model.nq},), got ({model.nq - 1},)"
    bad = half_sitting.copy()
    bad[10] = np.nan
    with pytest.raises(ValueError) as info:
        ik.solve(bad, targets)
    assert str(info.value) == "q must be finite, got NaN or inf"
    bad = half_sitting.copy()
    bad[3:7] *= 2.0
    with pytest.raises(ValueError) as info:
        ik.step(bad, targets)
    assert str(info.value) == (
        "q[3:7] (the free-flyer quaternion x, y, z, w) must have unit norm, got norm 2"
    )
    with pytest.raises(ValueError) as info:
        ik.step(half_sitting, targets, iterations=0)
    assert str(info.value) == "iterations must be a positive integer, got 0"
    with pytest.raises(ValueError) as info:
        ik.solve(half_sitting, targets, tolerance=0.0)
    assert str(info.value) == "tolerance must be positive and finite, got 0.0"
    with pytest.raises(TypeError) as info:
        ik.step(half_sitting, {"stance": "left"})
    assert str(info.value) == "targets must be IKTargets, got dict"


def test_targets_are_immutable_copies():
    position = np.array([0.1, 0.2, 0.3])
    pose = Pose(position, np.eye(3))
    position[0] = 9.0
    assert pose.position[0] == 0.1
    with pytest.raises(ValueError, match="read-only"):
        pose.rotation[0, 0] = 2.0


def test_bad_targets_raise():
    with pytest.raises(ValueError) as info:
        IKTargets(stance="both", com_position=np.zeros(3), waist_rotation=np.eye(3))
    assert str(info.value) == "stance must be 'left' or 'right', got 'both'"
    with pytest.raises(ValueError) as info:
        IKTargets(stance="left", com_position=[0.0, np.nan, 0.8], waist_rotation=np.eye(3))
    assert str(info.value) == "com_position must be finite, got NaN or inf"
    with pytest.raises(ShapeError) as info:
        IKTargets(stance="left", com_position=np.zeros(2), waist_rotation=np.eye(3))
    assert str(info.value) == "com_position must have shape (3,), got (2,)"
    with pytest.raises(InvalidRotationError):
        IKTargets(stance="left", com_position=np.zeros(3), waist_rotation=2.0 * np.eye(3))
    with pytest.raises(ValueError) as info:
        Pose([0.1, 0.2, np.inf], np.eye(3))
    assert str(info.value) == "position must be finite, got NaN or inf"
    with pytest.raises(TypeError) as info:
        IKTargets(
            stance="left",
            com_position=np.zeros(3),
            waist_rotation=np.eye(3),
            left_hand=(np.zeros(3), np.eye(3)),
        )
    assert str(info.value) == "left_hand must be a Pose or None, got tuple"
    with pytest.raises(ValueError) as info:
        IKTargets(stance="left", com_position=np.zeros(3), waist_rotation=np.eye(3), frame="W")
    assert str(info.value) == "frame must be 'stance' or 'world', got 'W'"


def test_bad_settings_raise(model):
    with pytest.raises(ValueError) as info:
        IKWeights(hand=[1.0, 1.0, 1.0, 0.0, 1.0, 1.0])
    assert (
        str(info.value)
        == "weights.hand must be positive and finite, got [1.0, 1.0, 1.0, 0.0, 1.0, 1.0]"
    )
    with pytest.raises(ShapeError) as info:
        IKWeights(com=[1.0, 2.0])
    assert str(info.value) == "weights.com must have shape (3,), got (2,)"
    with pytest.raises(ValueError) as info:
        WholeBodyIK(model, **FRAMES, damping=0.0)
    assert str(info.value) == "damping must be positive and finite, got 0.0"
    with pytest.raises(ValueError) as info:
        WholeBodyIK(model, **FRAMES, posture_weight=-1.0)
    assert str(info.value) == "posture_weight must be non-negative and finite, got -1.0"
    with pytest.raises(ShapeError) as info:
        WholeBodyIK(model, **FRAMES, nominal_posture=np.zeros(5))
    assert str(info.value) == f"nominal_posture must have shape ({model.nq},), got (5,)"


def test_weights_steer_the_compromise_between_conflicting_tasks(model, half_sitting):
    """With an unreachable hand target, a heavier hand weight brings that hand closer."""
    targets = _reaching_targets(model, half_sitting, 1.0)
    hand_error = []
    for weight in (0.3, 3.0):
        ik = WholeBodyIK(model, **FRAMES, weights=IKWeights(hand=weight), damping=1e-3)
        result = ik.solve(half_sitting, targets, max_iterations=400)
        hand_error.append(np.linalg.norm(result.errors[TASK_ROWS["left_hand"]]))
    assert hand_error[1] < 0.5 * hand_error[0]


# ---------------------------------------------------------------------------------- batch
def _batch_requests(model, half_sitting, iks):
    """One request per IK: each robot elsewhere, stances, held and reached hands, a hand out of
    reach (its elbow saturates: the active set) and a knee started below its limit."""
    rng = np.random.default_rng(11)
    requests = []
    for k, ik in enumerate(iks):
        stance = ("left", "right")[k % 2]
        q = _perturbed(model, half_sitting, rng, 0.1)
        if k == 2:
            targets = _reaching_targets(model, q, 1.0)
        else:
            targets = _targets_at(
                model, _perturbed(model, q, rng, 0.02), stance, hands=k % 3 != 1, swing=k != 3
            )
        if k == 4:
            q[model.joints[model.getJointId("r_knee")].idx_q] = -0.2
        requests.append(IKRequest(ik, q, targets, 2))
    return requests


@pytest.mark.parametrize("posture_weight", [0.0, 0.3])
def test_step_batch_is_each_robot_alone_bit_for_bit(model, half_sitting, posture_weight):
    iks = [
        WholeBodyIK(model, **FRAMES, nominal_posture=half_sitting, posture_weight=posture_weight)
        for _ in range(6)
    ]
    requests = _batch_requests(model, half_sitting, iks)
    batch = step_batch(requests)
    assert any(result.saturated.any() for result in batch)  # the active set ran
    for request, result in zip(requests, batch, strict=True):
        alone = request.ik.step(request.q, request.targets, 2, final_errors=False)
        assert result.q.tobytes() == alone.q.tobytes()
        assert result.errors.tobytes() == alone.errors.tobytes()
        np.testing.assert_array_equal(result.saturated, alone.saturated)


def test_step_batch_reads_a_deep_copy_of_an_ik_from_its_own_data(model, half_sitting):
    """The views of the data that the batch reads are rebound on a deep copy (snapshots)."""
    iks = [WholeBodyIK(model, **FRAMES) for _ in range(2)]
    copies = [copy.deepcopy(ik) for ik in iks]
    requests = _batch_requests(model, half_sitting, iks)
    moved = [request._replace(ik=c) for request, c in zip(requests, copies, strict=True)]
    for request, result in zip(moved, step_batch(moved), strict=True):
        alone = request.ik.step(request.q, request.targets, 2, final_errors=False)
        assert result.q.tobytes() == alone.q.tobytes()


def test_step_batch_keeps_what_it_stacks_only_for_the_same_iks(model, half_sitting):
    """The stacked limits and the per-stance frames are kept between periods: a batch of the
    same IKs twice, the IKs reordered, one replaced by a deep copy and the stances swapped are
    each robot alone, bit for bit."""
    iks = [WholeBodyIK(model, **FRAMES) for _ in range(3)]
    requests = _batch_requests(model, half_sitting, iks)
    swapped = [
        r._replace(targets=_batch_requests(model, half_sitting, iks)[(k + 1) % 3].targets)
        for k, r in enumerate(requests)
    ]
    orders = [
        requests,
        requests,
        requests[::-1],
        [requests[0]._replace(ik=copy.deepcopy(iks[0])), *requests[1:]],
        swapped,
    ]
    for batch in orders:
        for request, result in zip(batch, step_batch(batch), strict=True):
            alone = request.ik.step(request.q, request.targets, 2, final_errors=False)
            assert result.q.tobytes() == alone.q.tobytes()
            assert result.errors.tobytes() == alone.errors.tobytes()
    assert hasattr(iks[0], "_stacked_limits")  # kept on the first IK, weakly
    assert "_stacked_limits" not in copy.deepcopy(iks[0]).__dict__  # and not copied
