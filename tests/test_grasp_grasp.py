"""Tests of coop_envs.grasp.grasp: the Grasp class ties the modules together consistently."""

import re

import numpy as np
import pytest

from coop_envs._validation import ShapeError
from coop_envs.grasp import (
    Contact,
    ContactModel,
    Grasp,
    ferrari_canny_quality,
    first_order_form_closure,
    grasp_matrix,
    hand_jacobian,
)
from coop_envs.spatial import so3_exp

R_D1 = np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]])  # (6.22)
R_D2 = np.array([[0.0, 0.0, -1.0], [0.0, -1.0, 0.0], [-1.0, 0.0, 0.0]])


def soft_box(r=0.05):
    return Grasp(
        [
            Contact(rotation=R_D1, position=[-r, 0, 0], model="soft_finger", mu=0.5, gamma=0.01),
            Contact(rotation=R_D2, position=[r, 0, 0], model="soft_finger", mu=0.5, gamma=0.01),
        ]
    )


def test_public_entry_points_as_documented():
    g = soft_box()
    assert g.grasp_matrix.shape == (6, 8) and g.dimension == 8
    assert isinstance(g.is_force_closure(), bool) and g.is_force_closure()
    assert isinstance(g.quality(), float) and g.quality() > 0.0
    assert repr(g) == "Grasp([soft_finger, soft_finger], length_scale=0.05)"
    np.testing.assert_array_equal(g.grasp_matrix, grasp_matrix(g.contacts))
    assert not g.grasp_matrix.flags.writeable


def test_default_length_scale_is_the_largest_contact_distance():
    assert soft_box(0.2).length_scale == pytest.approx(0.2)
    at_origin = Grasp([Contact(np.eye(3), np.zeros(3), ContactModel.FIRM)])
    assert at_origin.length_scale == 1.0
    assert Grasp(soft_box().contacts, length_scale=0.3).length_scale == 0.3


def test_object_wrench_and_contact_velocities_are_transposes():
    g = soft_box()
    rng = np.random.default_rng(0)
    twist, components = rng.normal(size=6), rng.normal(size=8)
    # power balance (6.11): V_Oᵀ F_O = (Gᵀ V_O)ᵀ λ
    assert twist @ g.object_wrench(components) == pytest.approx(
        g.contact_velocities(twist) @ components
    )
    # squeezing along x_O with equal normal forces is an internal force: F_O = 0
    squeeze = np.array([0, 0, 1.0, 0, 0, 0, 1.0, 0])
    np.testing.assert_allclose(g.object_wrench(squeeze), 0.0, atol=1e-15)
    # opposite torsions produce a pure moment about x_O, (6.26)
    torsion = np.array([0, 0, 0, 1.0, 0, 0, 0, -1.0])
    np.testing.assert_allclose(g.object_wrench(torsion), [0, 0, 0, 2.0, 0, 0], atol=1e-15)


def test_normal_gap_jacobian_is_the_frictionless_grasp_matrix_transpose():
    rng = np.random.default_rng(1)
    contacts = [
        Contact(so3_exp(rng.normal(size=3)), rng.normal(size=3), "soft_finger", mu=1, gamma=1)
        for _ in range(5)
    ]
    frictionless = [Contact(k.rotation, k.position, "frictionless") for k in contacts]
    np.testing.assert_allclose(
        Grasp(contacts).normal_gap_jacobian, grasp_matrix(frictionless).T, atol=1e-15
    )
    assert Grasp(contacts).is_form_closure() == first_order_form_closure(
        grasp_matrix(frictionless).T
    )


def test_delegation_matches_the_module_functions():
    g = soft_box()
    jacobians = [np.arange(18.0).reshape(6, 3), np.ones((6, 2))]
    np.testing.assert_array_equal(g.hand_jacobian(jacobians), hand_jacobian(g.contacts, jacobians))
    assert g.quality(8, "circumscribed") == ferrari_canny_quality(
        g.contacts, 8, "circumscribed", g.length_scale
    )
    lower, upper = g.quality_bounds(8)
    assert lower <= upper
    assert g.support_function(np.eye(6)[0]) > 0.0


def test_bad_inputs_are_rejected():
    with pytest.raises(ValueError, match="a grasp needs at least one contact, got none"):
        Grasp([])
    with pytest.raises(TypeError, match=re.escape("contacts[0] must be a Contact, got dict")):
        Grasp([{"rotation": np.eye(3)}])
    with pytest.raises(
        ValueError, match=re.escape("length_scale must be a finite length > 0 [m], got -1")
    ):
        Grasp(soft_box().contacts, length_scale=-1.0)
    g = soft_box()
    with pytest.raises(ShapeError, match=re.escape("object_twist must have shape (6,), got (3,)")):
        g.contact_velocities(np.zeros(3))
    with pytest.raises(
        ShapeError, match=re.escape("contact_components must have shape (8,), got (6,)")
    ):
        g.object_wrench(np.zeros(6))
