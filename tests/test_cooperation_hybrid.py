"""Tests of coop_envs.cooperation.hybrid: (6.81)–(6.88)."""

import dataclasses

import numpy as np
import pytest

from coop_envs._validation import ShapeError
from coop_envs.cooperation import (
    HybridPositionForceLaw,
    InternalWrenchBasis,
    SelectionError,
    damped_pseudo_inverse,
    force_displacement,
    hybrid_displacement,
    joint_update,
    object_pose_error,
    relative_pose_errors,
    relative_poses,
    selection_vector,
    sum_matrix,
    team_basis,
    virtual_stick_references,
)
from coop_envs.spatial import pose_error, small_displacement, so3_exp, so3_log

EPS = 1e-6


def _exact_message(excinfo, message):
    assert str(excinfo.value) == message


def _rotation(rng, scale=1.0):
    return so3_exp(rng.normal(size=3) * scale)


def _internal_selection(p):
    """S of (6.86) selecting force control for every internal component, position for F^A."""
    return np.concatenate([np.zeros(6), np.ones(6 * (p - 1))])


def test_object_pose_error_is_the_chapter_6_83():
    rng = np.random.default_rng(10)
    r, r_des = rng.normal(size=3), rng.normal(size=3)
    rot, rot_des = _rotation(rng), _rotation(rng)
    error = object_pose_error(r, rot, r_des, rot_des)
    np.testing.assert_allclose(error[:3], r_des - r, atol=1e-15)
    np.testing.assert_allclose(error[3:], so3_log(rot.T @ rot_des), atol=1e-15)
    world = object_pose_error(r, rot, r_des, rot_des, world_frame=True)
    np.testing.assert_allclose(world, small_displacement(r, rot, r_des, rot_des), atol=1e-12)


def test_object_pose_error_jacobian_by_finite_differences():
    # At zero error, moving the object by the world-frame δX = [δr; δφ] changes the error
    # by −[δr; Rᵀ δφ] (body-frame angular part).
    rng = np.random.default_rng(11)
    r, rot = rng.normal(size=3), _rotation(rng)
    delta = rng.normal(size=6)
    moved = object_pose_error(r + EPS * delta[:3], so3_exp(EPS * delta[3:]) @ rot, r, rot)
    np.testing.assert_allclose(
        moved / EPS, -np.concatenate([delta[:3], rot.T @ delta[3:]]), atol=1e-6
    )


def _nominal_tips(rng, p):
    r_o, rot_o = rng.normal(size=3), _rotation(rng)
    return r_o, rot_o, np.tile(r_o, (p, 1)), np.tile(rot_o, (p, 1, 1))


@pytest.mark.parametrize("team", [[2], [2, 2], [2, 2, 2, 2]])
def test_relative_poses_jacobian_is_v_transpose(team):
    # (6.82): δX^I = Vᵀ δX_O, checked by finite displacements of the virtual-stick tips.
    basis = team_basis(team)
    p = basis.p
    rng = np.random.default_rng(12)
    _, rot_o, tips_r, tips_rot = _nominal_tips(rng, p)
    r0, rot0 = relative_poses(basis, tips_r, tips_rot, rot_o)
    np.testing.assert_allclose(rot0, np.tile(np.eye(3), (p - 1, 1, 1)), atol=1e-12)
    delta = rng.normal(size=(p, 6))
    moved_r = tips_r + EPS * delta[:, :3]
    moved_rot = np.stack(
        [so3_exp(EPS * d[3:]) @ rot for d, rot in zip(delta, tips_rot, strict=True)]
    )
    r1, rot1 = relative_poses(basis, moved_r, moved_rot, rot_o)
    numeric = np.hstack([(r1 - r0) / EPS, np.stack([so3_log(m) for m in rot1]) / EPS])
    analytic = basis.displacement_ai(delta.ravel())[6:].reshape(p - 1, 6)
    np.testing.assert_allclose(numeric, analytic, atol=1e-6)


def test_relative_pose_errors_6_84():
    rng = np.random.default_rng(13)
    r = rng.normal(size=(3, 3))
    rot = np.stack([_rotation(rng, 0.1) for _ in range(3)])
    r_des = rng.normal(size=(3, 3))
    rot_des = np.stack([_rotation(rng, 0.1) for _ in range(3)])
    errors = relative_pose_errors(r, rot, r_des, rot_des)
    assert errors.shape == (18,)
    for k in range(3):
        np.testing.assert_allclose(
            errors[6 * k : 6 * k + 6], pose_error(r[k], rot[k], r_des[k], rot_des[k]), atol=1e-15
        )
    world = relative_pose_errors(r, rot, r_des, rot_des, world_frame=True).reshape(3, 6)
    for k in range(3):
        np.testing.assert_allclose(world[k, 3:], so3_log(rot_des[k] @ rot[k].T), atol=1e-12)
    np.testing.assert_allclose(relative_pose_errors(r, rot, r, rot), 0.0, atol=1e-15)


def test_virtual_work_6_81_6_82():
    rng = np.random.default_rng(14)
    for team in ([2], [2, 2], [1, 2, 3], [2, 2, 2, 2]):
        basis = team_basis(team)
        f_o = rng.normal(size=6 * basis.p) * 30.0
        dx_o = rng.normal(size=6 * basis.p) * 1e-3
        f_ai = basis.wrench_ai(f_o)
        dx_ai = basis.displacement_ai(dx_o)
        assert f_ai @ dx_ai == pytest.approx(f_o @ dx_o, rel=1e-12, abs=1e-14)


def test_zero_selection_and_zero_position_error_give_zero_references():
    basis = team_basis([2, 2])
    rng = np.random.default_rng(15)
    law = HybridPositionForceLaw(basis, force_gains=np.full(24, 1e-3), selection=np.zeros(24))
    refs = law.stick_references(np.zeros(24), rng.normal(size=24) * 50, rng.normal(size=24))
    np.testing.assert_array_equal(refs, np.zeros((4, 6)))
    # S = 0 is pure position control: the references are (Uᵀ)^{-1} (δX^AI)_X.
    dx = rng.normal(size=24) * 1e-3
    np.testing.assert_allclose(
        law.stick_references(dx, rng.normal(size=24), rng.normal(size=24)),
        virtual_stick_references(basis, dx),
        atol=1e-15,
    )
    # The object part moves all virtual-stick tips together.
    dx_object = np.concatenate([rng.normal(size=6), np.zeros(18)])
    np.testing.assert_allclose(
        virtual_stick_references(basis, dx_object), np.tile(dx_object[:6], (4, 1)), atol=1e-15
    )


@pytest.mark.parametrize("team", [[2], [2, 2], [2, 2, 2, 2]])
def test_force_controlled_internal_directions_reduce_the_internal_force_error(team):
    # Stiff firm grasps: each arm's wrench on the object grows by k δX_Oj^ref. Force control
    # of the internal directions must move the references so that F^I approaches F^I,des,
    # without moving the object (δX^A = 0).
    basis = team_basis(team)
    p = basis.p
    stiffness = 5e4  # [N/m] and [N·m/rad]
    gain = 1e-5  # [m/N]; k·gain·eig(Q Qᵀ) lies in [0.25, 1], a contraction
    law = HybridPositionForceLaw(
        basis, force_gains=np.full(6 * p, gain), selection=_internal_selection(p)
    )
    rng = np.random.default_rng(16)
    f_applied = np.array([0.0, 0.0, 60.0, 0.0, 0.0, 0.0])
    f_o = basis.compose(f_applied, rng.normal(size=6 * (p - 1)) * 20.0)
    f_i_des = np.tile([0.0, 10.0, 0.0, 0.0, 0.0, 0.0], p - 1)
    f_ai_des = np.concatenate([f_applied, f_i_des])
    error0 = np.linalg.norm(basis.split(f_o)[1] - f_i_des)
    for step in range(100):
        _, f_i = basis.split(f_o)
        refs = law.stick_references(np.zeros(6 * p), f_o, f_ai_des)
        if step == 0:
            change = basis.split(stiffness * refs.ravel())[1]
            assert change @ (f_i_des - f_i) > 0.0  # moves toward the desired internal wrench
            np.testing.assert_allclose(basis.displacement_ai(refs.ravel())[:6], 0.0, atol=1e-15)
        f_o = f_o + stiffness * refs.ravel()
    f_a, f_i = basis.split(f_o)
    assert np.linalg.norm(f_i - f_i_des) < 1e-6 * error0
    np.testing.assert_allclose(f_a, f_applied, atol=1e-9)


def test_force_reference_sign_for_two_arms_squeezing():
    # F^I = ½(F_O2 − F_O1): asking for more +x internal force moves stick 2 along +x and
    # stick 1 along −x.
    basis = team_basis([2])
    law = HybridPositionForceLaw(
        basis, force_gains=np.full(12, 1e-3), selection=_internal_selection(2)
    )
    f_ai_des = np.zeros(12)
    f_ai_des[6] = 10.0
    refs = law.stick_references(np.zeros(12), np.zeros(12), f_ai_des)
    np.testing.assert_allclose(refs[:, 0], [-5e-3, 5e-3], atol=1e-15)
    np.testing.assert_allclose(refs[:, 1:], 0.0, atol=1e-15)


def test_wrench_jacobian_by_finite_differences():
    basis = team_basis([2, 2])
    rng = np.random.default_rng(17)
    gains = rng.uniform(1e-4, 1e-3, size=24)
    selection = rng.integers(0, 2, size=24).astype(float)
    law = HybridPositionForceLaw(basis, force_gains=gains, selection=selection)
    x, f_o, f_des = rng.normal(size=24), rng.normal(size=24) * 10, rng.normal(size=24)
    base = law.stick_references(x, f_o, f_des).ravel()
    numeric = np.column_stack(
        [(law.stick_references(x, f_o + 1e-3 * e, f_des).ravel() - base) / 1e-3 for e in np.eye(24)]
    )
    np.testing.assert_allclose(numeric, law.wrench_jacobian, atol=1e-9)
    # The fused maps equal the step-by-step (6.85)–(6.87).
    step = virtual_stick_references(
        basis,
        hybrid_displacement(selection, x, force_displacement(gains, f_des, basis.wrench_ai(f_o))),
    )
    np.testing.assert_allclose(base.reshape(4, 6), step, atol=1e-14)


def test_selection_validation():
    with pytest.raises(SelectionError) as excinfo:
        selection_vector([0, 1, 0.5], 3)
    _exact_message(
        excinfo,
        "selection entries must be 0 (position control) or 1 (force control), "
        "got selection[2] = 0.5",
    )
    with pytest.raises(ShapeError) as excinfo:
        selection_vector(np.ones((3, 3)), 3)
    _exact_message(excinfo, "selection must be diagonal; pass its diagonal as shape (3,)")
    with pytest.raises(ShapeError) as excinfo:
        selection_vector(np.ones(4), 3)
    _exact_message(excinfo, "selection must have shape (3,), got (4,)")
    np.testing.assert_array_equal(selection_vector(np.diag([1.0, 0.0]), 2), [1.0, 0.0])


def test_hybrid_displacement_6_86():
    x, f = np.arange(4.0), -np.arange(4.0) - 10
    np.testing.assert_array_equal(hybrid_displacement(np.zeros(4), x, f), x)
    np.testing.assert_array_equal(hybrid_displacement(np.ones(4), x, f), f)
    np.testing.assert_array_equal(hybrid_displacement([1, 0, 1, 0], x, f), [-10, 1, -12, 3])


def test_force_displacement_6_85():
    out = force_displacement([1.0, 2.0, 0.0], [1.0, 1.0, 1.0], [0.0, 2.0, 5.0])
    np.testing.assert_array_equal(out, [1.0, -2.0, 0.0])
    np.testing.assert_array_equal(
        force_displacement(np.diag([1.0, 2.0, 0.0]), [1.0, 1.0, 1.0], [0.0, 2.0, 5.0]), out
    )
    with pytest.raises(ValueError) as excinfo:
        force_displacement([1.0, -2.0], [0.0, 0.0], [0.0, 0.0])
    _exact_message(excinfo, "gains must be ≥ 0, got min -2")


def test_law_validates_its_parameters():
    basis = team_basis([2])
    with pytest.raises(ShapeError) as excinfo:
        HybridPositionForceLaw(basis, force_gains=np.ones(6), selection=np.zeros(12))
    _exact_message(excinfo, "force_gains must have shape (12,), got (6,)")
    with pytest.raises(ValueError) as excinfo:
        HybridPositionForceLaw(basis, force_gains=-np.ones(12), selection=np.zeros(12))
    _exact_message(excinfo, "force_gains must be ≥ 0, got min -1")
    law = HybridPositionForceLaw(basis, force_gains=np.ones(12), selection=np.zeros(12))
    with pytest.raises(dataclasses.FrozenInstanceError):
        law.selection = np.ones(12)
    with pytest.raises(ShapeError) as excinfo:
        law.stick_references(np.zeros(12), np.zeros(18), np.zeros(12))
    _exact_message(excinfo, "wrench_arms must have shape (12,), got (18,)")


def test_damped_pseudo_inverse():
    rng = np.random.default_rng(18)
    j = rng.normal(size=(6, 7))
    np.testing.assert_allclose(damped_pseudo_inverse(j, 0.0), np.linalg.pinv(j), atol=1e-12)
    lam = 0.1
    expected = np.linalg.solve(j.T @ j + lam**2 * np.eye(7), j.T)
    np.testing.assert_allclose(damped_pseudo_inverse(j, lam), expected, atol=1e-12)
    # At a singular Jacobian the damped step stays bounded by ‖δX‖/(2λ).
    singular = np.outer(rng.normal(size=6), rng.normal(size=7)) * 1e-6
    dx = rng.normal(size=6)
    assert np.linalg.norm(damped_pseudo_inverse(singular, lam) @ dx) <= np.linalg.norm(dx) / (
        2 * lam
    )
    with pytest.raises(ValueError) as excinfo:
        damped_pseudo_inverse(j, -1.0)
    _exact_message(excinfo, "damping must be a finite number ≥ 0, got -1.0")


LINKS = np.array([0.30, 0.25, 0.10])  # [m]


def _planar_fk(q):
    """Tip (x, y, φ) of a planar 3R arm."""
    angles = np.cumsum(q)
    return np.array([LINKS @ np.cos(angles), LINKS @ np.sin(angles), angles[-1]])


def _planar_jacobian(q):
    angles = np.cumsum(q)
    jac = np.zeros((3, 3))
    for i in range(3):
        jac[0, i] = -LINKS[i:] @ np.sin(angles[i:])
        jac[1, i] = LINKS[i:] @ np.cos(angles[i:])
        jac[2, i] = 1.0
    return jac


def test_joint_update_6_88_with_a_finite_difference_checked_jacobian():
    q = np.array([0.3, 0.6, -0.4])
    numeric = np.column_stack(
        [(_planar_fk(q + EPS * e) - _planar_fk(q - EPS * e)) / (2 * EPS) for e in np.eye(3)]
    )
    np.testing.assert_allclose(_planar_jacobian(q), numeric, atol=1e-9)
    target = _planar_fk(np.array([0.1, 0.9, -0.2]))
    for _ in range(8):
        q = joint_update(_planar_jacobian(q), target - _planar_fk(q), q, damping=1e-4)
    np.testing.assert_allclose(_planar_fk(q), target, atol=1e-9)
    with pytest.raises(ShapeError) as excinfo:
        joint_update(np.eye(3), np.zeros(6), np.zeros(3))
    _exact_message(excinfo, "displacement must have shape (3,), got (6,)")


def test_basis_from_groups_and_team_agree_for_the_hybrid_law():
    # The law depends only on the basis; (6.68)'s basis works as well as a team's.
    basis = InternalWrenchBasis.from_groups(3, [((0,), (1,)), ((1,), (2,))])
    law = HybridPositionForceLaw(basis, force_gains=np.full(18, 1e-3), selection=np.ones(18))
    f_o = np.random.default_rng(19).normal(size=18)
    refs = law.stick_references(np.zeros(18), f_o, basis.wrench_ai(f_o))
    np.testing.assert_allclose(refs, 0.0, atol=1e-15)
    assert sum_matrix(3).shape == (6, 18)
