"""Tests of the symmetry-type hybrid law on a grasp modelled by linear springs."""

import math

import numpy as np
import pytest

from coop_envs.controllers.carry import FOUR_ROBOT_LABEL_GAIN_SCALE, CarryConfig
from coop_envs.controllers.symmetry import SymmetryConfig, SymmetryLaw, grasp_sticks
from coop_envs.cooperation import team_basis
from coop_envs.spatial import so3_exp, wrenches_to_point

STIFFNESS = 2e4  # grasp stiffness [N/m]
ROT_STIFFNESS = 500.0  # [N·m/rad]


def two_robot_grasp():
    """Hands of robots A (at −x, facing +x) and B (at +x, facing −x) on a 0.4 m box at O = 0."""
    positions = np.array(
        [[-0.2, -0.15, 0.0], [-0.2, 0.15, 0.0], [0.2, 0.15, 0.0], [0.2, -0.15, 0.0]]
    )
    rot_a = so3_exp([0.0, np.pi / 2, 0.0])  # hand z into the box (+x)
    rot_b = so3_exp([0.0, -np.pi / 2, 0.0])
    rotations = np.stack([rot_a, rot_a, rot_b, rot_b])
    return positions, rotations


def spring_wrenches(ref_pos, ref_rot, nominal_pos, nominal_rot, bias):
    """Hand-on-object wrenches in {H}: springs from where each hand really is (reference plus a
    calibration bias, e.g. a robot's base estimate being off) to its place on the fixed object."""
    actual = ref_pos + bias
    force_world = STIFFNESS * (actual - nominal_pos)
    rotation_error = np.array(
        [
            so3_exp(np.zeros(3)) @ np.zeros(3)
            + 0.5 * np.array([m[2, 1] - m[1, 2], m[0, 2] - m[2, 0], m[1, 0] - m[0, 1]])
            for m in ref_rot @ np.transpose(nominal_rot, (0, 2, 1))
        ]
    )
    moment_world = ROT_STIFFNESS * rotation_error
    rot_t = np.transpose(ref_rot, (0, 2, 1))
    return np.concatenate(
        [np.einsum("pij,pj->pi", rot_t, force_world), np.einsum("pij,pj->pi", rot_t, moment_world)],
        1,
    )


def run(force_control, steps=300, bias_b=0.01, setpoint=None):
    positions, rotations = two_robot_grasp()
    stick, rho = grasp_sticks(positions, rotations, np.zeros(3), np.eye(3))
    basis = team_basis([2, 2], order="bottom_up")
    config = SymmetryConfig(  # gains for this soft spring model (k K_F = 0.04 per period)
        force_gain=2e-6,
        moment_gain=5e-5,
        force_control=force_control,
        internal_setpoint=setpoint or {},
    )
    law = SymmetryLaw(basis, stick, rho, object_mass=5.0, config=config)
    law.reset(positions, rotations)
    bias = np.zeros((4, 3))
    bias[2:, 0] = bias_b  # robot B believes its hands are 1 cm further in −x than they are
    ref_pos, ref_rot = positions.copy(), rotations.copy()
    history = []
    for _ in range(steps):
        wrenches = spring_wrenches(ref_pos, ref_rot, positions, rotations, bias)
        out = law.step(np.zeros(3), np.eye(3), ref_pos + bias, ref_rot, wrenches)
        ref_pos, ref_rot = out.hand_positions, out.hand_rotations
        history.append(out)
    return law, history


def test_measure_recomposes_the_hand_wrenches():
    positions, rotations = two_robot_grasp()
    stick, rho = grasp_sticks(positions, rotations, np.zeros(3), np.eye(3))
    basis = team_basis([2, 2], order="bottom_up")
    law = SymmetryLaw(basis, stick, rho, object_mass=5.0)
    wrenches = np.random.default_rng(0).normal(size=(4, 6))
    applied, internal = law.measure(positions, rotations, wrenches)
    recomposed = basis.compose(applied, internal).reshape(4, 6)
    np.testing.assert_allclose(
        recomposed, wrenches_to_point(rotations, positions, wrenches), atol=1e-12
    )


def test_force_control_removes_the_internal_force_of_a_calibration_bias():
    # the internal moments couple with the forces through the hands' offsets from O (a pure
    # x-squeeze by two hands at y = ±0.15 m is also an internal moment "12" about O), so the
    # integral law takes a couple of thousand periods to settle every component
    _, with_force = run(force_control=True, steps=2000)
    _, position_only = run(force_control=False, steps=50)
    ab = team_basis([2, 2], order="bottom_up").index("AB")
    f_ab_force = with_force[-1].wrench_internal[6 * ab]
    f_ab_position = position_only[-1].wrench_internal[6 * ab]
    # robot B pulls away by 1 cm on a 2e4 N/m grasp: ½ (2 hands · 200 N) = 200 N with position only
    assert f_ab_position == pytest.approx(200.0, rel=1e-6)
    assert abs(f_ab_force) < 1e-3 * abs(f_ab_position)
    assert np.abs(with_force[-1].internal_error).max() < 1e-2


def test_internal_setpoint_is_reached_as_a_squeeze():
    squeeze = {"AB": (-30.0, 0.0, 0.0, 0.0, 0.0, 0.0)}
    _, history = run(force_control=True, bias_b=0.0, setpoint=squeeze, steps=2000)
    ab = team_basis([2, 2], order="bottom_up").index("AB")
    np.testing.assert_allclose(
        history[-1].wrench_internal[6 * ab : 6 * ab + 6], squeeze["AB"], atol=1e-2
    )


def test_feedforward_carries_the_weight_equally_and_recomposes():
    positions, rotations = two_robot_grasp()
    stick, rho = grasp_sticks(positions, rotations, np.zeros(3), np.eye(3))
    basis = team_basis([2, 2], order="bottom_up")
    law = SymmetryLaw(basis, stick, rho, object_mass=5.0)
    law.reset(positions, rotations)
    feedforward = law.feedforward()
    applied, internal = law.measure(positions, rotations, feedforward)
    np.testing.assert_allclose(applied, [0, 0, 5.0 * 9.81, 0, 0, 0], atol=1e-9)
    np.testing.assert_allclose(internal, 0.0, atol=1e-9)


def sagging_arms(
    object_feedback_gain, sag, steps=400, max_object_correction=(0.05, 0.1), **options
):
    """Arms whose servos sag by ``sag`` [m] in {W} below every reference hand: the measured
    hand poses (forward kinematics) are the references shifted by it, the wrenches zero."""
    positions, rotations = two_robot_grasp()
    stick, rho = grasp_sticks(positions, rotations, np.zeros(3), np.eye(3))
    config = SymmetryConfig(
        object_feedback_gain=object_feedback_gain,
        max_object_correction=max_object_correction,
        **options,
    )
    law = SymmetryLaw(team_basis([2, 2], order="bottom_up"), stick, rho, 5.0, config)
    law.reset(positions, rotations)
    measured, ref_rot = positions + sag, rotations
    for _ in range(steps):
        out = law.step(np.zeros(3), np.eye(3), measured, ref_rot, np.zeros((4, 6)))
        measured, ref_rot = out.hand_positions + sag, out.hand_rotations
    tips = measured + np.einsum("pij,pj->pi", ref_rot, stick)
    return tips.mean(axis=0), out


def test_object_feedback_removes_the_sag_of_the_measured_object_pose():
    sag = np.array([0.0, 0.002, -0.005])
    # without the measured pose in the loop the object stays where the servos let it sag
    object_open, out_open = sagging_arms(0.0, sag)
    np.testing.assert_allclose(object_open, sag, atol=1e-12)
    np.testing.assert_array_equal(out_open.object_correction, 0.0)
    # with it, c integrates (6.83) on the measured tips: a fraction (1 − k_O)^400 of the sag is
    # left (3.1e-4 with k_O = 0.02)
    object_closed, out_closed = sagging_arms(0.02, sag)
    left = 0.98**400 * np.abs(sag)
    assert np.all(np.abs(object_closed) <= 1.01 * left + 1e-15)
    assert np.all(np.abs(object_closed) >= 0.5 * left)  # a geometric decay, not a jump
    np.testing.assert_allclose(out_closed.object_correction[:3], -sag, atol=2e-6)
    np.testing.assert_allclose(out_closed.object_correction[3:], 0.0, atol=1e-12)


def test_object_correction_is_bounded():
    _, out = sagging_arms(0.05, np.array([0.0, 0.0, -0.5]), max_object_correction=(0.03, 0.1))
    assert np.linalg.norm(out.object_correction[:3]) == pytest.approx(0.03, rel=1e-12)


def test_measured_stick_tips_put_the_measured_object_on_its_desired_pose():
    """(6.83) on the measured stick tips: with position_gain 1 one period takes a sag inside
    the per-period bound out of the measured object pose (dead-beat), with ½ half of it; on the
    reference tips (the default) the sag stays."""
    sag = np.array([0.0, 5e-4, -1e-3])
    on_reference, _ = sagging_arms(0.0, sag, steps=1)
    np.testing.assert_allclose(on_reference, sag, atol=1e-15)
    on_measured, _ = sagging_arms(0.0, sag, steps=1, stick_tips="measured")
    np.testing.assert_allclose(on_measured, 0.0, atol=1e-15)
    half, _ = sagging_arms(0.0, sag, steps=1, stick_tips="measured", position_gain=0.5)
    np.testing.assert_allclose(half, 0.5 * sag, atol=1e-15)
    # a sag past max_step_translation (2 mm) goes out at 2 mm per period
    large = np.array([0.0, 0.0, -5e-3])
    after_two, _ = sagging_arms(0.0, large, steps=2, stick_tips="measured")
    np.testing.assert_allclose(after_two, [0.0, 0.0, -1e-3], atol=1e-15)
    after_three, out = sagging_arms(0.0, large, steps=3, stick_tips="measured")
    np.testing.assert_allclose(after_three, 0.0, atol=1e-15)
    np.testing.assert_array_equal(out.object_correction, 0.0)


def two_robot_law(**options):
    positions, rotations = two_robot_grasp()
    stick, rho = grasp_sticks(positions, rotations, np.zeros(3), np.eye(3))
    basis = team_basis([2, 2], order="bottom_up")
    law = SymmetryLaw(basis, stick, rho, 5.0, SymmetryConfig(force_gain=1e-6, **options))
    law.reset(positions, rotations)
    return law, basis, positions, rotations


def test_wrench_filter_is_a_first_order_low_pass_of_its_time_constant():
    tau, period = 0.02, 0.005
    law, *_ = two_robot_law(wrench_filter=tau, period=period)
    step = np.random.default_rng(1).normal(size=(4, 6))
    law.filter_wrenches(np.zeros((4, 6)))  # the first sample starts the filter
    for n in range(1, 9):
        np.testing.assert_allclose(
            law.filter_wrenches(step), step * (1.0 - math.exp(-n * period / tau)), rtol=1e-12
        )
    raw, *_ = two_robot_law()
    assert raw.filter_wrenches(step) is step  # off: the reading itself


def test_the_law_measures_the_filtered_wrenches():
    law, _, positions, rotations = two_robot_law(wrench_filter=0.01)
    raw, *_ = two_robot_law()
    wrench = np.random.default_rng(2).normal(size=(4, 6))
    law.step(np.zeros(3), np.eye(3), positions, rotations, np.zeros((4, 6)))
    out = law.step(np.zeros(3), np.eye(3), positions, rotations, wrench)
    _, internal = raw.measure(positions, rotations, wrench * (1.0 - math.exp(-0.5)))
    np.testing.assert_allclose(out.wrench_internal, internal, atol=1e-12)


def test_label_gain_scale_scales_that_labels_force_correction_only():
    """One period with a 10 N internal-force error along x of every label: the reference
    sticks' relative displacement of AB is 3 times the unscaled one, the others equal."""
    outputs = {}
    for name, scale in (("scaled", {"AB": 3.0}), ("plain", {})):
        law, basis, positions, rotations = two_robot_law(label_gain_scale=scale)
        wrenches = np.zeros((4, 6))
        # hand-on-object forces whose internal part is 10 N along x of each label
        internal = np.zeros(6 * 3)
        internal[0::6] = 10.0
        applied = np.zeros(6)
        wrench_o = basis.compose(applied, internal).reshape(4, 6)
        rot_t = np.transpose(rotations, (0, 2, 1))
        wrenches[:, :3] = np.einsum("pij,pj->pi", rot_t, wrench_o[:, :3])
        moment_o = wrench_o[:, 3:] - np.cross(positions, wrench_o[:, :3])
        wrenches[:, 3:] = np.einsum("pij,pj->pi", rot_t, moment_o)
        out = law.step(np.zeros(3), np.eye(3), positions, rotations, wrenches)
        np.testing.assert_allclose(out.wrench_internal, internal, atol=1e-9)
        tips = out.hand_positions + np.einsum("pij,pj->pi", out.hand_rotations, law.stick_hand)
        displacement = np.zeros((4, 6))
        displacement[:, :3] = tips  # O at the origin: the tips' displacement from the grasp
        outputs[name] = basis.displacement_ai(displacement.ravel())[6:].reshape(3, 6)
    ab = team_basis([2, 2], order="bottom_up").index("AB")
    np.testing.assert_allclose(outputs["plain"][:, 0], -1e-5, rtol=1e-6)
    np.testing.assert_allclose(outputs["scaled"][ab, 0], 3.0 * outputs["plain"][ab, 0], rtol=1e-9)
    others = [j for j in range(3) if j != ab]
    np.testing.assert_allclose(outputs["scaled"][others], outputs["plain"][others], atol=1e-15)


def test_force_gain_factors_scale_one_period_of_the_force_correction():
    """The agents' gain residual: factors per label for one period act as label_gain_scale
    would, and the next period without them is the plain law again."""

    def internal_rows(law, basis, positions, rotations, factors):
        internal = np.zeros(6 * 3)
        internal[0::6] = 10.0
        wrench_o = basis.compose(np.zeros(6), internal).reshape(4, 6)
        rot_t = np.transpose(rotations, (0, 2, 1))
        wrenches = np.zeros((4, 6))
        wrenches[:, :3] = np.einsum("pij,pj->pi", rot_t, wrench_o[:, :3])
        moment_o = wrench_o[:, 3:] - np.cross(positions, wrench_o[:, :3])
        wrenches[:, 3:] = np.einsum("pij,pj->pi", rot_t, moment_o)
        before = law.hand_references
        out = law.step(
            np.zeros(3), np.eye(3), positions, rotations, wrenches, force_gain_factors=factors
        )
        tips = out.hand_positions + np.einsum("pij,pj->pi", out.hand_rotations, law.stick_hand)
        tips0 = before[0] + np.einsum("pij,pj->pi", before[1], law.stick_hand)
        displacement = np.zeros((4, 6))
        displacement[:, :3] = tips - tips0
        return basis.displacement_ai(displacement.ravel())[6:].reshape(3, 6)

    law, basis, positions, rotations = two_robot_law()
    plain = internal_rows(law, basis, positions, rotations, None)
    law, basis, positions, rotations = two_robot_law()
    factors = np.array([1.0, 0.5, 1.5])
    scaled = internal_rows(law, basis, positions, rotations, factors)
    np.testing.assert_allclose(scaled[:, 0], factors * plain[:, 0], rtol=1e-9)
    again = internal_rows(law, basis, positions, rotations, None)
    np.testing.assert_allclose(again[:, 0], plain[:, 0], rtol=1e-6)


def test_team_default_of_the_symmetry_law():
    two, four = CarryConfig().symmetry_for(2), CarryConfig().symmetry_for(4)
    assert two.object_feedback_gain == four.object_feedback_gain == 0.02
    assert two.wrench_filter == 0.0 and not two.label_gain_scale
    assert four.wrench_filter == 0.01 and four.label_gain_scale == FOUR_ROBOT_LABEL_GAIN_SCALE
    assert two.stick_tips == four.stick_tips == "reference"


def test_bad_configuration_messages():
    with pytest.raises(ValueError, match=r"SymmetryConfig\.wrench_filter must be finite and ≥ 0"):
        SymmetryConfig(wrench_filter=-0.01)
    with pytest.raises(ValueError, match=r"label_gain_scale\['AB'\] must be one or six"):
        SymmetryConfig(label_gain_scale={"AB": (1.0, 2.0)})
    with pytest.raises(ValueError, match=r"label_gain_scale names unknown internal wrenches"):
        two_robot_law(label_gain_scale={"XY": 2.0})
    with pytest.raises(
        ValueError,
        match=r"SymmetryConfig.stick_tips must be one of \['reference', 'measured'\], got 'fk'",
    ):
        SymmetryConfig(stick_tips="fk")
    with pytest.raises(ValueError, match=r"SymmetryConfig\.period must be a positive time"):
        SymmetryConfig(period=0.0)
    with pytest.raises(
        ValueError, match=r"SymmetryConfig.object_feedback_gain must lie in \[0, 1\)"
    ):
        SymmetryConfig(object_feedback_gain=1.0)
    with pytest.raises(
        ValueError, match=r"SymmetryConfig.max_object_correction must be two finite numbers"
    ):
        SymmetryConfig(max_object_correction=(0.05,))
    with pytest.raises(
        ValueError, match=r"SymmetryConfig.position_gain must lie in \(0, 1\], got 0.0"
    ):
        SymmetryConfig(position_gain=0.0)
    positions, rotations = two_robot_grasp()
    stick, rho = grasp_sticks(positions, rotations, np.zeros(3), np.eye(3))
    with pytest.raises(
        ValueError, match=r"internal_setpoint names unknown internal wrenches \['XY'\]"
    ):
        SymmetryLaw(
            team_basis([2, 2]), stick, rho, 5.0, SymmetryConfig(internal_setpoint={"XY": (0,) * 6})
        )
    law = SymmetryLaw(team_basis([2, 2]), stick, rho, 5.0)
    with pytest.raises(
        RuntimeError, match=r"call SymmetryLaw.reset\(hand_positions, hand_rotations\) first"
    ):
        law.step(np.zeros(3), np.eye(3), positions, rotations, np.zeros((4, 6)))
