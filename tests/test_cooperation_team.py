"""Tests of coop_envs.cooperation.team: the bases of (6.62)–(6.64), (6.71)–(6.80)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from coop_envs.cooperation import InternalWrenchBasis, sum_matrix, team_basis, team_definitions

I6 = np.eye(6)


def _exact_message(excinfo, message):
    assert str(excinfo.value) == message


def _blocks(matrix):
    scalars = matrix[::6, ::6]
    np.testing.assert_allclose(matrix, np.kron(scalars, I6), atol=1e-13)
    return scalars


def _pair(f_o, i, j):
    """F^I_ij = ½(F_Oj − F_Oi) of (6.67), 1-based arm numbers, from stacked (p, 6) wrenches."""
    return 0.5 * (f_o[j - 1] - f_o[i - 1])


def test_two_humanoids_6_72_to_6_74():
    basis = team_basis([2, 2], order="bottom_up")
    assert basis.labels == ("12", "34", "AB")
    q = 0.5 * np.array([[-1, 1, 0, 0], [0, 0, -1, 1], [-1, -1, 1, 1]])
    np.testing.assert_allclose(_blocks(basis.Q), q)  # (6.72)
    np.testing.assert_allclose(_blocks(basis.split_matrix), np.vstack([np.ones(4), q]))  # (6.73)
    u = np.array(
        [
            [0.25, -1, 0, -0.5],
            [0.25, 1, 0, -0.5],
            [0.25, 0, -1, 0.5],
            [0.25, 0, 1, 0.5],
        ]
    )
    np.testing.assert_allclose(_blocks(basis.U), u, atol=1e-13)  # (6.74)
    np.testing.assert_allclose(_blocks(basis.sum_inverse), np.full((4, 1), 0.25), atol=1e-13)
    np.testing.assert_allclose(_blocks(basis.V), u[:, 1:], atol=1e-13)


def test_two_humanoids_between_robot_wrench_is_a_sum_of_pair_wrenches_6_71():
    basis = team_basis([2, 2], order="bottom_up")
    f_o = np.random.default_rng(4).normal(size=(4, 6))
    f_i = basis.split(f_o.ravel())[1]
    # (6.71) prints "F12 + F24", which is not internal to the robots; the definition gives
    # ½((F3 + F4) − (F1 + F2)) = F13 + F24, as (6.76) states for four robots.
    np.testing.assert_allclose(
        basis.component(f_i, "AB"), _pair(f_o, 1, 3) + _pair(f_o, 2, 4), atol=1e-14
    )
    np.testing.assert_allclose(basis.component(f_i, "12"), _pair(f_o, 1, 2), atol=1e-14)
    np.testing.assert_allclose(basis.component(f_i, "34"), _pair(f_o, 3, 4), atol=1e-14)


def test_two_humanoids_top_down_is_a_reordering():
    top = team_basis([2, 2])
    bottom = team_basis([2, 2], order="bottom_up")
    assert top.labels == ("AB", "12", "34")
    for label in bottom.labels:
        lt, lb = top.index(label), bottom.index(label)
        np.testing.assert_allclose(
            top.Q[6 * lt : 6 * lt + 6], bottom.Q[6 * lb : 6 * lb + 6], atol=0.0
        )


def test_four_humanoids_6_75_to_6_80():
    basis = team_basis([2, 2, 2, 2])
    assert basis.labels == ("(AB)(CD)", "AB", "CD", "12", "34", "56", "78")
    rng = np.random.default_rng(5)
    f_o = rng.normal(size=(8, 6))
    f_i = basis.split(f_o.ravel())[1]
    robot = f_o.reshape(4, 2, 6).sum(axis=1)  # F_OA … F_OD
    # (6.75)–(6.77), and their pair-sum forms.
    np.testing.assert_allclose(
        basis.component(f_i, "(AB)(CD)"),
        0.5 * (robot[2] + robot[3]) - 0.5 * (robot[0] + robot[1]),
        atol=1e-14,
    )
    np.testing.assert_allclose(
        basis.component(f_i, "(AB)(CD)"),
        _pair(f_o, 1, 5) + _pair(f_o, 2, 6) + _pair(f_o, 3, 7) + _pair(f_o, 4, 8),
        atol=1e-14,
    )
    np.testing.assert_allclose(
        basis.component(f_i, "AB"), _pair(f_o, 1, 3) + _pair(f_o, 2, 4), atol=1e-14
    )
    np.testing.assert_allclose(
        basis.component(f_i, "CD"), _pair(f_o, 5, 7) + _pair(f_o, 6, 8), atol=1e-14
    )
    for i in (1, 3, 5, 7):
        np.testing.assert_allclose(
            basis.component(f_i, f"{i}{i + 1}"), _pair(f_o, i, i + 1), atol=1e-14
        )
    # The legible rows of (6.78)/(6.79): the (AB)(CD), AB and 12 rows and the 78 row.
    q = 2.0 * _blocks(basis.Q)
    np.testing.assert_allclose(q[0], [-1, -1, -1, -1, 1, 1, 1, 1])
    np.testing.assert_allclose(q[1], [-1, -1, 1, 1, 0, 0, 0, 0])
    np.testing.assert_allclose(q[3], [-1, 1, 0, 0, 0, 0, 0, 0])
    np.testing.assert_allclose(q[6], [0, 0, 0, 0, 0, 0, -1, 1])
    # The legible entries of (6.80): first column 1/8 E, (AB)(CD) column ∓1/4 E, AB and CD
    # columns ∓1/2 E on their robots' arms, 12 … 78 columns ∓E on the robot's two arms.
    u = _blocks(basis.U)
    np.testing.assert_allclose(u[:, 0], np.full(8, 1 / 8), atol=1e-13)
    np.testing.assert_allclose(u[:, 1], [-0.25] * 4 + [0.25] * 4, atol=1e-13)
    np.testing.assert_allclose(u[:, 2], [-0.5, -0.5, 0.5, 0.5, 0, 0, 0, 0], atol=1e-13)
    np.testing.assert_allclose(u[:, 3], [0, 0, 0, 0, -0.5, -0.5, 0.5, 0.5], atol=1e-13)
    np.testing.assert_allclose(u[:, 4:], np.kron(np.eye(4), [[-1], [1]]), atol=1e-13)


def test_four_humanoids_bottom_up_order():
    assert team_basis([2, 2, 2, 2], order="bottom_up").labels == (
        "12",
        "34",
        "56",
        "78",
        "AB",
        "CD",
        "(AB)(CD)",
    )


def test_single_dual_arm_robot_is_the_virtual_stick():
    basis = team_basis([2])
    assert basis.labels == ("12",)
    np.testing.assert_allclose(basis.V, np.vstack([-I6, I6]), atol=1e-15)  # (6.62)
    assert team_basis([1, 1]).labels == ("AB",)


def test_unequal_teams():
    basis = team_basis([2, 2, 2])
    assert basis.labels == ("(AB)C", "AB", "12", "34", "56")
    # The chapter's ½(Σ_B − Σ_A) between 4 and 2 arms makes zero internal wrenches put half the
    # load on robot C; the balanced weighting keeps equal shares.
    np.testing.assert_allclose(
        _blocks(basis.sum_inverse)[:, 0], [1 / 8] * 4 + [1 / 4] * 2, atol=1e-13
    )
    balanced = team_basis([2, 2, 2], weighting="balanced")
    np.testing.assert_allclose(balanced.sum_inverse, np.linalg.pinv(sum_matrix(6)), atol=1e-13)
    assert team_basis([3, 1], order="bottom_up").labels == ("12", "(12)3", "AB")
    assert team_basis([3, 1]).labels == ("AB", "(12)3", "12")


def test_team_definitions_expose_groups():
    definitions = team_definitions([2, 2])
    assert definitions == [
        (0, (0, 1), (2, 3), "AB"),
        (0, (0,), (1,), "12"),
        (0, (2,), (3,), "34"),
    ]


@settings(max_examples=40, deadline=None)
@given(st.lists(st.integers(1, 4), min_size=1, max_size=6).filter(lambda c: sum(c) >= 2))
def test_any_team_gives_a_valid_basis(counts):
    for order in ("top_down", "bottom_up"):
        basis = team_basis(counts, order=order)
        p = sum(counts)
        assert isinstance(basis, InternalWrenchBasis)
        assert basis.p == p
        assert len(set(basis.labels)) == p - 1
        np.testing.assert_allclose(basis.split_matrix @ basis.U, np.eye(6 * p), atol=1e-11)
        np.testing.assert_allclose(sum_matrix(p) @ basis.V, 0.0, atol=1e-11)


@pytest.mark.parametrize(
    ("team", "message"),
    [
        ([], "arms_per_robot must name at least one robot, got an empty sequence"),
        ([2, 0], "arms_per_robot[1] must be an integer ≥ 1 (arms of robot B), got 0"),
        ("2", "arms_per_robot[0] must be an integer ≥ 1 (arms of robot A), got '2'"),
        (5, "arms_per_robot must be a sequence of arm counts such as [2, 2], got 5"),
        ([1], "a team needs at least 2 arms in total for an internal wrench, got 1"),
        ([1] * 27, "at most 26 robots are supported (robot letters A–Z), got 27"),
    ],
)
def test_bad_teams(team, message):
    with pytest.raises(ValueError) as excinfo:
        team_basis(team)
    _exact_message(excinfo, message)


def test_bad_order():
    with pytest.raises(ValueError) as excinfo:
        team_basis([2, 2], order="random")
    _exact_message(excinfo, "order must be 'top_down' or 'bottom_up', got 'random'")
