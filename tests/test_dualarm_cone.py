"""Contact wrench cone of a rectangle (Caron et al. 2015) and the friction margin."""

import numpy as np
import pytest

from coop_envs.dualarm.cone import friction_margin, inscribed_pyramid, rectangle_cwc


def _corner_wrench(forces, half_x, half_y):
    corners = np.array(
        [[half_x, half_y, 0], [half_x, -half_y, 0], [-half_x, half_y, 0], [-half_x, -half_y, 0]]
    )
    return np.concatenate([forces.sum(0), np.cross(corners, forces).sum(0)])


def test_wrenches_of_corner_forces_inside_the_pyramids_satisfy_every_row():
    mu, half_x, half_y = 0.6, 0.05, 0.03
    a = rectangle_cwc(mu, half_x, half_y)
    rng = np.random.default_rng(0)
    for _ in range(2000):
        fz = rng.uniform(0.0, 1.0, 4)
        tangential = mu * fz[:, None] * rng.uniform(-1.0, 1.0, (4, 2))
        forces = np.column_stack([tangential, fz])
        assert np.all(a @ _corner_wrench(forces, half_x, half_y) <= 1e-12)


def test_cone_is_tight_at_a_pure_corner_sliding_force():
    mu, half_x, half_y = 0.5, 0.04, 0.02
    forces = np.zeros((4, 3))
    forces[0] = [mu, mu, 1.0]  # one corner on the pyramid's edge
    rows = rectangle_cwc(mu, half_x, half_y) @ _corner_wrench(forces, half_x, half_y)
    assert np.isclose(rows.max(), 0.0, atol=1e-12)
    outside = _corner_wrench(forces * [1.1, 1.0, 1.0], half_x, half_y)
    assert (rectangle_cwc(mu, half_x, half_y) @ outside).max() > 0


def test_friction_margin_is_signed_distance_to_the_coulomb_cone():
    wrench = np.array([[3.0, 4.0, 20.0, 0, 0, 0], [3.0, 4.0, 5.0, 0, 0, 0]])
    assert friction_margin(wrench, 0.5) == pytest.approx([5.0, -2.5])


def test_bad_cone_parameters_are_refused():
    with pytest.raises(ValueError, match="mu must be a positive finite number, got -1"):
        rectangle_cwc(-1, 0.1, 0.1)


def test_the_inscribed_pyramid_stays_inside_the_coulomb_cone():
    """The QP's cone (μ/√2 per axis) must not plan a corner force MuJoCo's elliptic cone of μ
    cannot transmit; the pyramid of μ per axis does, by √2 at its corners."""
    mu = 0.5
    angles = np.linspace(0.0, 2 * np.pi, 7201)  # every 0.05°, the diagonals among them
    for per_axis, worst in ((inscribed_pyramid(mu), 1.0), (mu, np.sqrt(2.0))):
        # the largest force of the pyramid in each direction, f_z = 1
        scale = per_axis / np.maximum(np.abs(np.cos(angles)), np.abs(np.sin(angles)))
        ratio = scale / mu  # ‖f_t‖ / (μ f_z)
        assert ratio.max() == pytest.approx(worst, rel=1e-4)
    assert inscribed_pyramid(mu) == pytest.approx(mu / np.sqrt(2.0))


def test_the_palm_qp_plans_inside_the_coulomb_cone():
    """At zero squeeze the palm QP holds the box's weight with the least normal force its cone
    allows. With the palms turned 45° about their normals the weight loads both tangent axes:
    the pyramid of μ per axis would plan f_n = 3.5 N, ‖f_t‖/(μ f_n) = √2, which MuJoCo's
    elliptic cone does not transmit; the inscribed pyramid plans 5 N, on the Coulomb cone."""
    from coop_envs.dualarm.object_model import contact_map
    from coop_envs.dualarm.wrench_qp import ContactWrenchQP
    from coop_envs.spatial import so3_exp

    mu, half = 0.5, 0.025
    rotations = []
    for normal in ((0.0, 1.0, 0.0), (0.0, -1.0, 0.0)):  # into the box from its -y and +y faces
        z = np.array(normal)
        x = so3_exp(0.25 * np.pi * z) @ np.array([0.0, 0.0, 1.0])
        rotations.append(np.column_stack([x, np.cross(z, x), z]))
    positions = np.array([[0.0, -0.095, 0.0], [0.0, 0.095, 0.0]])
    cmap = contact_map(np.zeros(3), positions, np.array(rotations))
    weight = np.array([0.0, 0.0, 5.0, 0.0, 0.0, 0.0])  # hold 5 N up at the CoM
    qp = ContactWrenchQP(mu, half, half, 0.2)
    x = qp.solve(cmap, weight, np.full(6, 1e5), np.zeros(12), 1e-6).reshape(2, 6)
    assert np.allclose(cmap @ x.ravel(), weight, atol=1e-3)
    assert np.all(friction_margin(x, mu) >= -1e-3)
    assert np.allclose(x[:, 2], 5.0, rtol=1e-3)
