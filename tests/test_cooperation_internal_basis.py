"""Tests of coop_envs.cooperation.internal_basis: (6.42)–(6.47), (6.62)–(6.70)."""

import dataclasses

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from coop_envs._validation import ShapeError
from coop_envs.cooperation import (
    DependentDefinitionsError,
    InternalWrenchBasis,
    InternalWrenchDefinitionError,
    definition_coefficients,
    load_sharing_inverse,
    null_space_projector,
    pair_label,
    sum_matrix,
)

I6 = np.eye(6)


def _exact_message(excinfo, message):
    assert str(excinfo.value) == message


def _blocks(matrix):
    """The scalar factor of each 6×6 block of a matrix made of multiples of E_6."""
    rows, cols = matrix.shape[0] // 6, matrix.shape[1] // 6
    scalars = matrix[::6, ::6]
    np.testing.assert_allclose(matrix, np.kron(scalars, I6), atol=1e-13)
    assert scalars.shape == (rows, cols)
    return scalars


def test_virtual_stick_for_two_arms_6_62_to_6_64():
    basis = InternalWrenchBasis.from_groups(2, [((0,), (1,))])
    assert basis.labels == ("12",)
    np.testing.assert_allclose(basis.Q, 0.5 * np.hstack([-I6, I6]))
    # (6.62): V = [−E; E], i.e. (6.46) with ξ = −1; (6.63): E^# is the pseudo-inverse.
    np.testing.assert_allclose(basis.V, np.vstack([-I6, I6]), atol=1e-15)
    np.testing.assert_allclose(basis.sum_inverse, np.linalg.pinv(sum_matrix(2)), atol=1e-15)
    np.testing.assert_allclose(basis.U, np.block([[0.5 * I6, -I6], [0.5 * I6, I6]]), atol=1e-15)
    rng = np.random.default_rng(1)
    f1, f2 = rng.normal(size=6), rng.normal(size=6)
    f_a, f_i = basis.split(np.concatenate([f1, f2]))
    np.testing.assert_allclose(f_a, f1 + f2, atol=1e-15)
    np.testing.assert_allclose(f_i, 0.5 * (f2 - f1), atol=1e-15)  # (6.64)


def test_case_study_6_45_to_6_47_pseudo_inverse_form_equals_reduced_form():
    # (6.41) with the pseudo-inverse and any F^a equals (6.42) with F^I = ½(F^a_2 − F^a_1).
    basis = InternalWrenchBasis.from_groups(2, [((0,), (1,))])
    rng = np.random.default_rng(2)
    f_applied, arbitrary = rng.normal(size=6), rng.normal(size=12)
    lam = [0.5, 0.5]
    f_o = load_sharing_inverse(lam) @ f_applied + null_space_projector(lam) @ arbitrary
    f_i = 0.5 * (arbitrary[6:] - arbitrary[:6])
    np.testing.assert_allclose(basis.compose(f_applied, f_i), f_o, atol=1e-14)
    np.testing.assert_allclose(basis.split(f_o)[1], f_i, atol=1e-14)


def test_three_arms_6_68_to_6_70():
    basis = InternalWrenchBasis.from_groups(3, [((0,), (1,)), ((1,), (2,))])
    assert basis.labels == ("12", "23")
    np.testing.assert_allclose(_blocks(basis.Q), 0.5 * np.array([[-1, 1, 0], [0, -1, 1]]))
    # (6.69)
    np.testing.assert_allclose(
        _blocks(basis.split_matrix), [[1, 1, 1], [-0.5, 0.5, 0], [0, -0.5, 0.5]]
    )
    # (6.70): the printed inverse 1/3[[E, −4E, −2E], [E, 2E, −2E], [E, 2E, 4E]] checks out.
    np.testing.assert_allclose(
        3.0 * _blocks(basis.U), [[1, -4, -2], [1, 2, -2], [1, 2, 4]], atol=1e-13
    )
    np.testing.assert_allclose(3.0 * _blocks(basis.sum_inverse), [[1], [1], [1]], atol=1e-13)
    np.testing.assert_allclose(3.0 * _blocks(basis.V), [[-4, -2], [2, -2], [2, 4]], atol=1e-13)


def test_three_arms_dependency_is_named():
    with pytest.raises(DependentDefinitionsError) as excinfo:
        InternalWrenchBasis.from_groups(3, [((0,), (1,)), ((1,), (2,)), ((2,), (0,))])
    _exact_message(
        excinfo,
        "internal-wrench definitions are linearly dependent: F31 = −(F12 + F23); "
        "p = 3 arms have p − 1 = 2 independent internal wrenches, so drop or replace F31",
    )
    assert excinfo.value.dependency == "F31 = −(F12 + F23)"


def test_dependency_with_general_coefficients():
    # F13 = ½(F3 − F1) = F12 + F23.
    with pytest.raises(DependentDefinitionsError) as excinfo:
        InternalWrenchBasis.from_groups(4, [((0,), (1,)), ((1,), (2,)), ((0,), (2,))])
    assert excinfo.value.dependency == "F13 = F12 + F23"
    with pytest.raises(DependentDefinitionsError) as excinfo:
        InternalWrenchBasis.from_groups(
            4, [((0,), (1,)), ((2,), (3,)), ((0, 1), (2, 3)), ((0,), (3,))]
        )
    # F14 = ½(F4 − F1) = ½(F12 + F34 + F(12)(34)), with F(12)(34) = ½(F3 + F4 − F1 − F2).
    assert excinfo.value.dependency == "F14 = 1/2·F12 + 1/2·F34 + 1/2·F(12)(34)"


def test_a_duplicate_definition_is_dependent():
    with pytest.raises(DependentDefinitionsError) as excinfo:
        InternalWrenchBasis.from_groups(3, [((0,), (1,)), ((0,), (1,))])
    assert excinfo.value.dependency == "F12 = F12"


def test_too_few_definitions():
    with pytest.raises(InternalWrenchDefinitionError) as excinfo:
        InternalWrenchBasis.from_groups(4, [((0,), (1,)), ((2,), (3,))])
    _exact_message(
        excinfo,
        "p = 4 arms need p − 1 = 3 internal-wrench definitions (6(p − 1) = 18 components), got 2",
    )


@pytest.mark.parametrize(
    ("definitions", "message"),
    [
        (
            [((0, 1), (1, 2)), ((0,), (1,))],
            "definition 0: arm 1 is in both groups A = (0, 1) and B = (1, 2); "
            "the groups must be disjoint",
        ),
        (
            [((0,), (3,)), ((0,), (1,))],
            "definition 0: arm index 3 out of range for p = 3 arms (valid: 0 … 2, 0-based)",
        ),
        (
            [((0,), (1,)), ((), (2,))],
            "definition 1: group A is empty; each group needs at least one arm",
        ),
        (
            [((0,), (1, 1)), ((0,), (2,))],
            "definition 0: group B = (1, 1) repeats an arm",
        ),
        (
            [((0,), (1,)), (0, 2)],
            "definition 1 must be a pair of arm groups (A, B) such as ((0,), (1,)), got (0, 2)",
        ),
        (
            [((0,), (1.5,)), ((0,), (2,))],
            "definition 0: arm indices must be integers, got 1.5 in group B",
        ),
    ],
)
def test_malformed_definitions(definitions, message):
    with pytest.raises(InternalWrenchDefinitionError) as excinfo:
        InternalWrenchBasis.from_groups(3, definitions)
    _exact_message(excinfo, message)


def test_p_must_be_at_least_two():
    with pytest.raises(ValueError) as excinfo:
        InternalWrenchBasis.from_groups(1, [])
    _exact_message(excinfo, "p (the number of arms) must be an integer ≥ 2, got 1")


def test_labels_must_match_definitions():
    with pytest.raises(ValueError) as excinfo:
        InternalWrenchBasis.from_groups(3, [((0,), (1,)), ((1,), (2,))], labels=["a"])
    _exact_message(excinfo, "labels must name each of the 2 definitions, got 1")


def test_direct_construction_validates_q():
    with pytest.raises(ShapeError) as excinfo:
        InternalWrenchBasis(Q=np.zeros((6, 18)), labels=("a",))
    _exact_message(excinfo, "Q must have shape (6(p − 1), 6p) with p ≥ 2, got (6, 18)")
    with pytest.raises(DependentDefinitionsError) as excinfo:
        InternalWrenchBasis(Q=np.hstack([I6, I6]), labels=("sum",))
    _exact_message(
        excinfo,
        "[E; Q] is singular (rank 6 of 12): the rows of Q must be independent of each other "
        "and of E_{6×6p} (6.66)",
    )
    with pytest.raises(ValueError) as excinfo:
        InternalWrenchBasis(Q=np.hstack([-I6, I6]), labels=("a", "b"))
    _exact_message(excinfo, "labels must name the p − 1 = 1 internal wrenches, got 2")
    with pytest.raises(ValueError) as excinfo:
        q = np.kron([[-1.0, 1.0, 0.0], [0.0, -1.0, 1.0]], I6)
        InternalWrenchBasis(Q=q, labels=("a", "a"))
    _exact_message(excinfo, "labels must be distinct, got ('a', 'a')")


def test_a_general_q_is_accepted():
    # Force and moment rows weighted differently: still a valid, non-Kronecker basis.
    q = np.hstack([-np.diag([1, 1, 1, 2, 2, 2]), np.diag([1, 1, 1, 2, 2, 2])]) / 2
    basis = InternalWrenchBasis(Q=q, labels=("12",))
    np.testing.assert_allclose(basis.split_matrix @ basis.U, np.eye(12), atol=1e-14)
    np.testing.assert_allclose(sum_matrix(2) @ basis.V, 0.0, atol=1e-14)


def _random_basis(data):
    """A random valid basis: a random recursive bisection of a random permutation of arms."""
    p = data.draw(st.integers(2, 9))
    order = data.draw(st.permutations(range(p)))
    definitions = []
    stack = [list(order)]
    while stack:
        group = stack.pop()
        if len(group) < 2:
            continue
        cut = data.draw(st.integers(1, len(group) - 1))
        definitions.append((tuple(group[:cut]), tuple(group[cut:])))
        stack += [group[:cut], group[cut:]]
    weighting = data.draw(st.sampled_from(["half", "balanced"]))
    return p, InternalWrenchBasis.from_groups(p, definitions, weighting=weighting)


@settings(max_examples=40, deadline=None)
@given(st.data())
def test_basis_identities_and_round_trips(data):
    p, basis = _random_basis(data)
    e = sum_matrix(p)
    n = 6 * p
    assert basis.Q.shape == (n - 6, n)
    assert basis.U.shape == (n, n)
    assert basis.V.shape == (n, n - 6)
    # E U = [E_6 0] and [E; Q] U = E_6p, (6.42)–(6.43), (6.66).
    np.testing.assert_allclose(e @ basis.U, np.hstack([I6, np.zeros((6, n - 6))]), atol=1e-12)
    np.testing.assert_allclose(basis.split_matrix @ basis.U, np.eye(n), atol=1e-12)
    np.testing.assert_allclose(e @ basis.sum_inverse @ e, e, atol=1e-12)
    rng = np.random.default_rng(data.draw(st.integers(0, 2**31)))
    f_o = rng.normal(size=n) * 20.0
    f_a, f_i = basis.split(f_o)
    np.testing.assert_allclose(f_a, e @ f_o, atol=1e-12)
    np.testing.assert_allclose(basis.compose(f_a, f_i), f_o, atol=1e-12)
    f_a2, f_i2 = rng.normal(size=6), rng.normal(size=n - 6)
    back_a, back_i = basis.split(basis.compose(f_a2, f_i2))
    np.testing.assert_allclose(back_a, f_a2, atol=1e-12)
    np.testing.assert_allclose(back_i, f_i2, atol=1e-12)
    # Changing the internal wrenches leaves the applied wrench E F_O unchanged.
    np.testing.assert_allclose(e @ basis.compose(f_a, f_i + f_i2), e @ f_o, atol=1e-12)
    # (6.82), (6.87): displacement maps are inverse to each other.
    dx = rng.normal(size=n)
    np.testing.assert_allclose(basis.stick_displacements(basis.displacement_ai(dx)), dx, atol=1e-12)


def test_split_and_compose_are_batched():
    basis = InternalWrenchBasis.from_groups(3, [((0,), (1,)), ((1,), (2,))])
    f_o = np.random.default_rng(3).normal(size=(5, 4, 18))
    f_a, f_i = basis.split(f_o)
    assert f_a.shape == (5, 4, 6) and f_i.shape == (5, 4, 12)
    np.testing.assert_allclose(basis.compose(f_a, f_i), f_o, atol=1e-13)
    np.testing.assert_allclose(f_i[2, 1], basis.split(f_o[2, 1])[1], atol=1e-14)


def test_shapes_must_match_p():
    basis = InternalWrenchBasis.from_groups(3, [((0,), (1,)), ((1,), (2,))])
    with pytest.raises(ShapeError) as excinfo:
        basis.split(np.zeros(24))
    _exact_message(
        excinfo, "wrench_arms must have shape (18,) or (..., 18) for p = 3 arms, got (24,)"
    )
    with pytest.raises(ShapeError) as excinfo:
        basis.compose(np.zeros(6), np.zeros(6))
    _exact_message(
        excinfo, "wrench_internal must have shape (12,) or (..., 12) for p = 3 arms, got (6,)"
    )


def test_labels_index_and_component():
    basis = InternalWrenchBasis.from_groups(3, [((0,), (1,)), ((1,), (2,))])
    assert basis.index("23") == 1
    f_i = np.arange(12.0)
    np.testing.assert_array_equal(basis.component(f_i, "23"), np.arange(6.0, 12.0))
    with pytest.raises(ValueError) as excinfo:
        basis.index("13")
    _exact_message(excinfo, "no internal wrench is labelled '13'; the labels are ('12', '23')")


def test_basis_is_frozen_and_read_only():
    basis = InternalWrenchBasis.from_groups(2, [((0,), (1,))])
    with pytest.raises(dataclasses.FrozenInstanceError):
        basis.Q = np.zeros((6, 12))
    with pytest.raises(ValueError):
        basis.U[0, 0] = 1.0


def test_weighting_balanced_matches_half_for_equal_groups_only():
    definitions = [((0, 1), (2,)), ((0,), (1,))]
    half = definition_coefficients(3, definitions)
    balanced = definition_coefficients(3, definitions, "balanced")
    np.testing.assert_allclose(half, [[-0.5, -0.5, 0.5], [-0.5, 0.5, 0.0]])
    np.testing.assert_allclose(balanced, [[-1 / 3, -1 / 3, 2 / 3], [-0.5, 0.5, 0.0]])
    # With "balanced" zero internal wrenches mean equal sharing, E^# = E^+.
    basis = InternalWrenchBasis.from_groups(3, definitions, weighting="balanced")
    np.testing.assert_allclose(basis.sum_inverse, np.linalg.pinv(sum_matrix(3)), atol=1e-14)
    with pytest.raises(ValueError) as excinfo:
        definition_coefficients(3, definitions, "uniform")
    _exact_message(excinfo, "weighting must be 'half' or 'balanced', got 'uniform'")


def test_pair_label():
    assert pair_label(["1"], ["2"]) == "12"
    assert pair_label(["A", "B"], ["C", "D"]) == "(AB)(CD)"
    assert pair_label(["1", "2"], ["3"]) == "(12)3"
    assert pair_label(["9"], ["10"]) == "9,10"
