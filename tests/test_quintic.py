"""The quintic blend: its end conditions and its derivatives by finite differences."""

import numpy as np
import pytest

from coop_envs.quintic import quintic


def test_ends_at_rest_with_zero_acceleration():
    s, ds, dds = quintic(np.array([0.0, 1.0]))
    assert np.array_equal(s, [0.0, 1.0])
    assert np.array_equal(ds, [0.0, 0.0])
    assert np.array_equal(dds, [0.0, 0.0])
    assert quintic(0.5) == pytest.approx((0.5, 1.875, 0.0))


def test_derivatives_match_finite_differences():
    tau = np.linspace(0.05, 0.95, 19)
    h = 1e-6
    _, ds, dds = quintic(tau)
    (s_lo, ds_lo, _), (s_hi, ds_hi, _) = quintic(tau - h), quintic(tau + h)
    assert np.allclose((s_hi - s_lo) / (2 * h), ds, atol=1e-8)
    assert np.allclose((ds_hi - ds_lo) / (2 * h), dds, atol=1e-6)


def test_a_float_and_an_array_give_the_same_bits():
    """The shake reference calls it with floats, the swing foot with arrays."""
    tau = np.linspace(0.0, 1.0, 101)
    array = np.array(quintic(tau))
    floats = np.array([quintic(float(t)) for t in tau]).T
    assert np.array_equal(array, floats)
