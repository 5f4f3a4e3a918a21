"""Contact wrench cone of a rectangle (Caron et al. 2015) and the friction margin."""

import numpy as np
import pytest

from coop_envs.dualarm.cone import friction_margin, rectangle_cwc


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
