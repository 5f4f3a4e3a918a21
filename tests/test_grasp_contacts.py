"""Tests of coop_envs.grasp.contacts: constraint bases and contact validation."""

import re

import numpy as np
import pytest

from coop_envs._validation import ShapeError
from coop_envs.grasp import Contact, ContactModel, InvalidContactError
from coop_envs.spatial import InvalidRotationError, so3_exp

ROTATION = so3_exp([0.3, -0.2, 0.5])


@pytest.mark.parametrize(
    ("model", "rows"),
    [
        (ContactModel.FRICTIONLESS, [2]),
        (ContactModel.POINT_WITH_FRICTION, [0, 1, 2]),
        (ContactModel.SOFT_FINGER, [0, 1, 2, 5]),
        (ContactModel.FIRM, [0, 1, 2, 3, 4, 5]),
    ],
)
def test_constraint_basis_selects_the_transmitted_components(model, rows):
    basis = model.constraint_basis
    assert basis.shape == (6, len(rows)) == (6, model.dimension)
    np.testing.assert_array_equal(basis, np.eye(6)[:, rows])
    np.testing.assert_array_equal(basis.T @ basis, np.eye(len(rows)))
    assert not basis.flags.writeable


def test_point_with_friction_basis_is_the_chapter_628():
    expected = np.zeros((6, 3))
    expected[:3, :3] = np.eye(3)  # (6.28)
    np.testing.assert_array_equal(ContactModel.POINT_WITH_FRICTION.constraint_basis, expected)


def test_contact_normalises_inputs_and_is_immutable():
    contact = Contact(ROTATION.tolist(), [0.1, 0, 0], "soft_finger", mu=0.5, gamma=0.01)
    assert contact.model is ContactModel.SOFT_FINGER
    np.testing.assert_allclose(contact.normal, ROTATION[:, 2])
    assert contact.constraint_basis.shape == (6, 4)
    with pytest.raises(ValueError, match="read-only"):
        contact.position[0] = 1.0
    with pytest.raises(AttributeError):
        contact.mu = 1.0


def test_parse_accepts_member_names_and_values():
    assert ContactModel.parse("FIRM") is ContactModel.FIRM
    assert ContactModel.parse("point_with_friction") is ContactModel.POINT_WITH_FRICTION
    assert ContactModel.parse(ContactModel.SOFT_FINGER) is ContactModel.SOFT_FINGER


def test_unknown_model_is_rejected():
    message = (
        "unknown contact model 'sticky'; expected one of ContactModel.FRICTIONLESS, "
        "ContactModel.POINT_WITH_FRICTION, ContactModel.SOFT_FINGER, ContactModel.FIRM"
    )
    with pytest.raises(InvalidContactError, match=re.escape(message)):
        Contact(ROTATION, np.zeros(3), "sticky")
    with pytest.raises(InvalidContactError, match="unknown contact model 3"):
        Contact(ROTATION, np.zeros(3), 3)


def test_non_rotation_is_rejected():
    with pytest.raises(InvalidRotationError, match="rotation is not a rotation matrix"):
        Contact(2.0 * np.eye(3), np.zeros(3), ContactModel.FRICTIONLESS)
    with pytest.raises(InvalidRotationError, match=re.escape("det R = -1")):
        Contact(np.diag([1.0, 1.0, -1.0]), np.zeros(3), ContactModel.FRICTIONLESS)


def test_wrong_shapes_are_rejected():
    with pytest.raises(ShapeError, match=re.escape("position must have shape (3,), got (2,)")):
        Contact(ROTATION, [0.0, 1.0], ContactModel.FRICTIONLESS)
    with pytest.raises(ShapeError, match=re.escape("rotation must have shape (3, 3), got (2, 2)")):
        Contact(np.eye(2), np.zeros(3), ContactModel.FRICTIONLESS)


@pytest.mark.parametrize("mu", [0.0, -0.3])
@pytest.mark.parametrize("model", ["point_with_friction", "soft_finger"])
def test_friction_models_need_positive_mu(model, mu):
    with pytest.raises(InvalidContactError, match=f"mu must be > 0 for a {model} contact"):
        Contact(ROTATION, np.zeros(3), model, mu=mu, gamma=0.01)


def test_soft_finger_needs_positive_gamma():
    message = (
        "gamma must be > 0 [m] for a soft_finger contact, got 0; use "
        "ContactModel.POINT_WITH_FRICTION for a contact without torsional friction"
    )
    with pytest.raises(InvalidContactError, match=re.escape(message)):
        Contact(ROTATION, np.zeros(3), ContactModel.SOFT_FINGER, mu=0.5)


def test_coefficients_must_be_finite_non_negative_numbers():
    with pytest.raises(InvalidContactError, match=re.escape("mu must be finite and ≥ 0, got -1")):
        Contact(ROTATION, np.zeros(3), ContactModel.FRICTIONLESS, mu=-1.0)
    with pytest.raises(InvalidContactError, match="gamma must be finite and ≥ 0, got nan"):
        Contact(ROTATION, np.zeros(3), ContactModel.FIRM, gamma=float("nan"))
    with pytest.raises(InvalidContactError, match="mu must be a real number, got 'high'"):
        Contact(ROTATION, np.zeros(3), ContactModel.FIRM, mu="high")
