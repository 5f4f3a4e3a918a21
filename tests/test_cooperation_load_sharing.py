"""Tests of coop_envs.cooperation.load_sharing: (6.40), (6.41), (6.45), (6.48), (6.49)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from coop_envs._validation import ShapeError
from coop_envs.cooperation import (
    LoadSharingError,
    distribute_wrench,
    load_sharing_inverse,
    null_space_projector,
    sum_matrix,
)

I6 = np.eye(6)


def _exact_message(excinfo, message):
    assert str(excinfo.value) == message


@pytest.mark.parametrize("p", [1, 2, 3, 8])
def test_sum_matrix_is_a_row_of_identities(p):
    e = sum_matrix(p)
    assert e.shape == (6, 6 * p)
    wrenches = np.random.default_rng(p).normal(size=(p, 6))
    np.testing.assert_allclose(e @ wrenches.ravel(), wrenches.sum(axis=0), atol=1e-12)


@pytest.mark.parametrize("bad", [0, -1, 2.0, True, "2"])
def test_sum_matrix_rejects_bad_p(bad):
    with pytest.raises(ValueError) as excinfo:
        sum_matrix(bad)
    _exact_message(excinfo, f"p (the number of arms) must be an integer ≥ 1, got {bad!r}")


def test_case_study_6_45_pseudo_inverse_and_projector_for_two_arms():
    # (6.45): E^+ = ½[E; E], N = ½[[E, −E], [−E, E]].
    pinv = load_sharing_inverse([0.5, 0.5])
    np.testing.assert_allclose(pinv, np.linalg.pinv(sum_matrix(2)), atol=1e-14)
    np.testing.assert_allclose(pinv, 0.5 * np.vstack([I6, I6]))
    expected_n = 0.5 * np.block([[I6, -I6], [-I6, I6]])
    np.testing.assert_allclose(null_space_projector([0.5, 0.5]), expected_n, atol=1e-15)


def test_case_study_6_45_null_space_terms_are_redundant_with_6_47():
    # The second and third terms of (6.45) both lie along ξ[E; −E] of (6.46)–(6.47).
    rng = np.random.default_rng(0)
    f_a1, f_a2 = rng.normal(size=6), rng.normal(size=6)
    n = null_space_projector([0.5, 0.5])
    null_part = n @ np.concatenate([f_a1, f_a2])
    v = np.vstack([I6, -I6])  # (6.46) with ξ = 1
    f_ia = 0.5 * (f_a1 - f_a2)
    np.testing.assert_allclose(null_part, v @ f_ia, atol=1e-14)


@pytest.mark.parametrize("p", [2, 3, 5, 8])
def test_equal_weights_give_the_pseudo_inverse(p):
    np.testing.assert_allclose(
        load_sharing_inverse(np.full(p, 1.0 / p)), np.linalg.pinv(sum_matrix(p)), atol=1e-14
    )


weights_strategy = st.integers(2, 8).flatmap(
    lambda p: st.lists(st.floats(0.0, 10.0), min_size=p, max_size=p).filter(lambda w: sum(w) > 1e-3)
)


@settings(max_examples=40, deadline=None)
@given(weights_strategy)
def test_load_sharing_inverse_is_a_generalised_inverse(raw):
    lam = np.array(raw) / np.sum(raw)
    lam /= lam.sum()
    p = lam.size
    e = sum_matrix(p)
    sharing = load_sharing_inverse(lam)
    assert sharing.shape == (6 * p, 6)
    # (6.48): E E^# E = E, and in fact E E^# = E_6.
    np.testing.assert_allclose(e @ sharing @ e, e, atol=1e-12)
    np.testing.assert_allclose(e @ sharing, I6, atol=1e-12)
    n = null_space_projector(lam)
    np.testing.assert_allclose(e @ n, 0.0, atol=1e-12)
    np.testing.assert_allclose(n @ n, n, atol=1e-12)


@settings(max_examples=40, deadline=None)
@given(weights_strategy, st.integers(0, 2**31))
def test_distribution_sums_to_the_applied_wrench(raw, seed):
    lam = np.array(raw) / np.sum(raw)
    lam /= lam.sum()
    p = lam.size
    rng = np.random.default_rng(seed)
    f_applied = rng.normal(size=6) * [10, 10, 10, 1, 1, 1]
    arbitrary = rng.normal(size=6 * p)
    f_o = distribute_wrench(f_applied, lam)
    # (6.49): arm j carries λ_j F^A.
    np.testing.assert_allclose(f_o.reshape(p, 6), np.outer(lam, f_applied), atol=1e-12)
    f_o_null = distribute_wrench(f_applied, lam, arbitrary)
    np.testing.assert_allclose(sum_matrix(p) @ f_o_null, f_applied, atol=1e-10)
    np.testing.assert_allclose(f_o_null, f_o + null_space_projector(lam) @ arbitrary, atol=1e-10)


def test_case_study_6_49_uneven_sharing():
    # Arm 1 carries 60 % of the load, arms 2 and 3 20 % each: λ_1 = 1 − λ_2 − λ_3.
    f_applied = np.array([0.0, 0.0, 100.0, 0.0, 5.0, 0.0])
    f_o = distribute_wrench(f_applied, [0.6, 0.2, 0.2]).reshape(3, 6)
    np.testing.assert_allclose(f_o[:, 2], [60.0, 20.0, 20.0])
    np.testing.assert_allclose(f_o[:, 4], [3.0, 1.0, 1.0])


def test_negative_weight_is_rejected():
    with pytest.raises(LoadSharingError) as excinfo:
        load_sharing_inverse([1.2, -0.2])
    _exact_message(excinfo, "load-sharing coefficients must be ≥ 0 (6.48), got weights[1] = -0.2")


def test_weights_not_summing_to_one_are_rejected():
    with pytest.raises(LoadSharingError) as excinfo:
        load_sharing_inverse([0.5, 0.3, 0.1])
    _exact_message(
        excinfo,
        "load-sharing coefficients must sum to 1 (6.48), got sum = 0.9; "
        "divide the weights by their sum",
    )


@pytest.mark.parametrize("bad", [[], [[0.5, 0.5]], 1.0])
def test_weights_of_wrong_shape_are_rejected(bad):
    with pytest.raises(ShapeError) as excinfo:
        load_sharing_inverse(bad)
    shape = np.asarray(bad, dtype=float).shape
    _exact_message(excinfo, f"weights must have shape (p,) with p ≥ 1, got {shape}")


def test_arbitrary_wrench_must_match_p():
    with pytest.raises(ShapeError) as excinfo:
        distribute_wrench(np.zeros(6), [0.5, 0.5], np.zeros(18))
    _exact_message(excinfo, "wrench_arbitrary must have shape (12,), got (18,)")
