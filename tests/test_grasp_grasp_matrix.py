"""Tests of coop_envs.grasp.grasp_matrix: (6.2), (6.9)–(6.12) against the chapter and FD."""

import re

import numpy as np
import pytest

from coop_envs._validation import ShapeError
from coop_envs.grasp import (
    Contact,
    ContactModel,
    contact_frame_jacobian,
    grasp_matrix,
    hand_jacobian,
    object_wrench,
    partial_grasp_matrix,
)
from coop_envs.spatial import skew, so3_exp, so3_log, wrenches_to_point

R = 0.05  # half-width of the box of Fig. 6.6 [m]
R_D1 = np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]])  # (6.22)
R_D2 = np.array([[0.0, 0.0, -1.0], [0.0, -1.0, 0.0], [-1.0, 0.0, 0.0]])


def box_contacts(model):
    return [
        Contact(R_D1, [-R, 0.0, 0.0], model, mu=0.5, gamma=0.01),
        Contact(R_D2, [R, 0.0, 0.0], model, mu=0.5, gamma=0.01),
    ]


def random_contacts(rng, models):
    return [
        Contact(so3_exp(rng.normal(size=3)), rng.normal(scale=0.1, size=3), m, mu=0.4, gamma=0.01)
        for m in models
    ]


ALL_MODELS = list(ContactModel)


def test_partial_grasp_matrix_is_the_62_product():
    rng = np.random.default_rng(0)
    rot, r = so3_exp(rng.normal(size=3)), rng.normal(size=3)
    left = np.block([[rot.T, np.zeros((3, 3))], [np.zeros((3, 3)), rot.T]])
    right = np.block([[np.eye(3), -skew(r)], [np.zeros((3, 3)), np.eye(3)]])
    np.testing.assert_allclose(partial_grasp_matrix(rot, r), left @ right, atol=1e-15)


def test_soft_finger_box_reproduces_the_legible_rows_of_625():
    g_t = grasp_matrix(box_contacts(ContactModel.SOFT_FINGER)).T  # (8, 6)
    printed = {  # rows of (6.25) that survived the OCR, r = R
        0: [0, 0, -1, 0, -R, 0],
        1: [0, 1, 0, 0, 0, -R],
        2: [1, 0, 0, 0, 0, 0],
        3: [0, 0, 0, 1, 0, 0],
        4: [0, 0, -1, 0, R, 0],
        6: [-1, 0, 0, 0, 0, 0],
        7: [0, 0, 0, -1, 0, 0],
    }
    for row, values in printed.items():
        np.testing.assert_allclose(g_t[row], values, atol=1e-15, err_msg=f"row {row}")
    # the garbled sixth row, derived: f_y of contact 2 along −y_W with moment −r about z_W
    np.testing.assert_allclose(g_t[5], [0, -1, 0, 0, 0, -R], atol=1e-15)


def test_point_contact_box_reproduces_629_and_leaves_m_x_uncontrolled():
    g = grasp_matrix(box_contacts(ContactModel.POINT_WITH_FRICTION))  # (6, 6)
    expected_t = np.array(
        [
            [0, 0, -1, 0, -R, 0],
            [0, 1, 0, 0, 0, -R],
            [1, 0, 0, 0, 0, 0],
            [0, 0, -1, 0, R, 0],
            [0, -1, 0, 0, 0, -R],
            [-1, 0, 0, 0, 0, 0],
        ]
    )  # (6.29)
    np.testing.assert_allclose(g.T, expected_t, atol=1e-15)
    np.testing.assert_array_equal(g[3], np.zeros(6))  # (6.30): no moment about x_O


@pytest.mark.parametrize("seed", range(4))
def test_grasp_matrix_transpose_matches_finite_differences_of_contact_motion(seed):
    rng = np.random.default_rng(seed)
    contacts = random_contacts(rng, ALL_MODELS)
    g = grasp_matrix(contacts)
    twist = rng.normal(size=6)  # V_O = [v_O; ω_O] at O_O in {W}
    r_o, rot_o = rng.normal(size=3), so3_exp(rng.normal(size=3))
    h = 1e-6

    def contact_pose(t, k):
        step = so3_exp(twist[3:] * t)
        body_offset = rot_o.T @ k.position  # the contact point is fixed on the object
        return r_o + twist[:3] * t + step @ rot_o @ body_offset, step @ k.rotation

    rows = []
    for k in contacts:
        p_plus, rot_plus = contact_pose(h, k)
        p_minus, rot_minus = contact_pose(-h, k)
        velocity = (p_plus - p_minus) / (2 * h)
        omega = so3_log(rot_plus @ rot_minus.T) / (2 * h)
        twist_contact = np.concatenate([k.rotation.T @ velocity, k.rotation.T @ omega])
        rows.append(k.constraint_basis.T @ twist_contact)
    np.testing.assert_allclose(g.T @ twist, np.concatenate(rows), atol=1e-8)


@pytest.mark.parametrize("seed", range(3))
def test_object_wrench_equals_the_sum_of_transformed_contact_wrenches(seed):
    rng = np.random.default_rng(seed)
    contacts = random_contacts(rng, ALL_MODELS)
    g = grasp_matrix(contacts)
    components = rng.normal(size=g.shape[1])
    wrenches, start = [], 0
    for k in contacts:
        wrenches.append(k.constraint_basis @ components[start : start + k.model.dimension])
        start += k.model.dimension
    rotations = np.array([k.rotation for k in contacts])
    offsets = np.array([k.position for k in contacts])
    independent = wrenches_to_point(rotations, offsets, np.array(wrenches)).sum(axis=0)
    np.testing.assert_allclose(object_wrench(g, components), independent, atol=1e-12)


def test_power_balance_611():
    rng = np.random.default_rng(7)
    contacts = random_contacts(rng, ALL_MODELS)
    g = grasp_matrix(contacts)
    twist, components = rng.normal(size=6), rng.normal(size=g.shape[1])
    power_object = twist @ object_wrench(g, components)
    power_contacts = sum(
        (partial_grasp_matrix(k.rotation, k.position) @ twist)
        @ (k.constraint_basis @ components[s : s + k.model.dimension])
        for k, s in zip(
            contacts, np.cumsum([0] + [k.model.dimension for k in contacts])[:-1], strict=True
        )
    )
    np.testing.assert_allclose(power_object, power_contacts, rtol=1e-12)


def finger_kinematics(base, lengths, angles):
    """A 3-joint finger (yaw, pitch, pitch): fingertip position and orientation in {W}."""
    axes = [np.array([0.0, 0.0, 1.0]), np.array([0.0, 1.0, 0.0]), np.array([0.0, 1.0, 0.0])]
    rot, pos = np.eye(3), np.array(base, dtype=float)
    joints = []
    for axis, length, angle in zip(axes, lengths, angles, strict=True):
        joints.append((pos.copy(), rot @ axis))
        rot = rot @ so3_exp(axis * angle)
        pos = pos + rot @ np.array([length, 0.0, 0.0])
    return pos, rot, joints


def geometric_jacobian(base, lengths, angles):
    tip, _, joints = finger_kinematics(base, lengths, angles)
    return np.array([np.concatenate([np.cross(z, tip - p), z]) for p, z in joints]).T  # (6, 3)


def test_hand_jacobian_matches_finite_differences_of_the_fingertips():
    rng = np.random.default_rng(3)
    fingers = [([0.0, 0.0, 0.0], [0.05, 0.04, 0.03]), ([0.02, 0.1, 0.0], [0.04, 0.04, 0.02])]
    angles = [rng.normal(size=3), rng.normal(size=3)]
    models = [ContactModel.SOFT_FINGER, ContactModel.POINT_WITH_FRICTION]
    contacts, jacobians = [], []
    for (base, lengths), q, model in zip(fingers, angles, models, strict=True):
        tip, rot_tip, _ = finger_kinematics(base, lengths, q)
        contacts.append(Contact(rot_tip, tip - [0.0, 0.05, 0.0], model, mu=0.5, gamma=0.01))
        jacobians.append(contact_frame_jacobian(rot_tip, geometric_jacobian(base, lengths, q)))
    jac = hand_jacobian(contacts, jacobians)
    assert jac.shape == (7, 6)
    rates = rng.normal(size=6)
    h = 1e-6
    expected = []
    for (base, lengths), q, dq, k in zip(
        fingers, angles, np.split(rates, 2), contacts, strict=True
    ):
        p_plus, r_plus, _ = finger_kinematics(base, lengths, q + h * dq)
        p_minus, r_minus, _ = finger_kinematics(base, lengths, q - h * dq)
        v = k.rotation.T @ (p_plus - p_minus) / (2 * h)
        w = k.rotation.T @ so3_log(r_plus @ r_minus.T) / (2 * h)
        expected.append(k.constraint_basis.T @ np.concatenate([v, w]))  # (6.3), (6.9)
    np.testing.assert_allclose(jac @ rates, np.concatenate(expected), atol=1e-8)
    np.testing.assert_array_equal(jac[:4, 3:], 0.0)  # block diagonal
    np.testing.assert_array_equal(jac[4:, :3], 0.0)


def test_bad_inputs_are_rejected():
    contacts = box_contacts(ContactModel.SOFT_FINGER)
    with pytest.raises(ValueError, match="a grasp needs at least one contact, got none"):
        grasp_matrix([])
    with pytest.raises(TypeError, match=re.escape("contacts[1] must be a Contact, got ndarray")):
        grasp_matrix([contacts[0], np.eye(3)])
    with pytest.raises(
        ShapeError, match=re.escape("finger_jacobians must hold one (6, n_k) array per contact (2)")
    ):
        hand_jacobian(contacts, [np.zeros((6, 3))])
    with pytest.raises(
        ShapeError, match=re.escape("finger_jacobians[1] must have shape (6, n), got (3, 3)")
    ):
        hand_jacobian(contacts, [np.zeros((6, 3)), np.zeros((3, 3))])
    with pytest.raises(
        ShapeError, match=re.escape("jacobian_world must have shape (6, n), got (6,)")
    ):
        contact_frame_jacobian(np.eye(3), np.zeros(6))
    g = grasp_matrix(contacts)
    with pytest.raises(
        ShapeError, match=re.escape("contact_components must have shape (8,), got (6,)")
    ):
        object_wrench(g, np.zeros(6))
    with pytest.raises(
        ShapeError, match=re.escape("grasp_matrix_world must have shape (6, c), got (8, 6)")
    ):
        object_wrench(g.T, np.zeros(6))
