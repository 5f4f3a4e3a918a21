"""Tests of coop_envs.cooperation.virtual_linkage: (6.50)–(6.61)."""

import numpy as np
import pytest

from coop_envs._validation import ShapeError
from coop_envs.cooperation import (
    RankDeficientLinkageError,
    force_transmission_matrices,
    grasp_description_matrix,
    linkage_pairs,
    solve_virtual_linkage,
    virtual_linkage,
    virtual_linkage_matrix,
)
from coop_envs.spatial import wrenches_to_point

S3 = np.sqrt(3.0) / 2.0
# Grasp points whose e_ij are those of (6.59), centred on O.
TRIANGLE = np.array([[0.0, S3, 0.0], [-0.5, 0.0, 0.0], [0.5, 0.0, 0.0]]) - [0.0, S3 / 3, 0.0]
# Grasp points whose e_12, e_23, e_34, e_41, e_24 are those of (6.61), centred on O.
SQUARE = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0]]) - [
    0.5,
    0.5,
    0.0,
]


def _exact_message(excinfo, message):
    assert str(excinfo.value) == message


def _unit(v):
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


def test_pair_order_follows_the_chapter():
    assert linkage_pairs(2) == ((0, 1),)
    assert linkage_pairs(3) == ((0, 1), (1, 2), (2, 0))  # 12, 23, 31 of (6.58)
    assert linkage_pairs(4) == ((0, 1), (1, 2), (2, 3), (3, 0), (0, 2), (1, 3))  # (6.60)
    assert len(linkage_pairs(7)) == 21


def test_equilateral_triangle_6_58_6_59_has_rank_three():
    v_l = virtual_linkage_matrix(TRIANGLE)
    assert v_l.shape == (9, 3)
    e12, e23, e31 = _unit([-0.5, -S3, 0]), _unit([1, 0, 0]), _unit([-0.5, S3, 0])
    zero = np.zeros(3)
    expected = np.block(
        [
            [e12[:, None], zero[:, None], -e31[:, None]],  # e13 = −e31
            [-e12[:, None], e23[:, None], zero[:, None]],
            [zero[:, None], -e23[:, None], e31[:, None]],
        ]
    )
    np.testing.assert_allclose(v_l, expected, atol=1e-15)
    linkage = virtual_linkage(TRIANGLE)
    assert linkage.labels == ("12", "23", "31")
    assert linkage.rank == 3
    assert linkage.self_stress.shape == (3, 0)
    assert linkage.G.shape == (3 + 9 + 6, 18)
    assert linkage.G_rank == 18
    assert linkage.is_full_rank


def test_square_6_60_6_61_has_rank_five():
    v_l = virtual_linkage_matrix(SQUARE)
    assert v_l.shape == (12, 6)
    e = {
        "12": [0, -1, 0],
        "23": [1, 0, 0],
        "34": [0, 1, 0],
        "41": [-1, 0, 0],
        # (6.61) prints e13 = (−1, −1, 0)/√2, which no square with the other five e_ij has;
        # from the same grasp points it is (1, −1, 0)/√2.
        "13": _unit([1, -1, 0]),
        "24": _unit([1, 1, 0]),
    }
    for k, (i, j) in enumerate(linkage_pairs(4)):
        label = f"{i + 1}{j + 1}"
        np.testing.assert_allclose(v_l[3 * i : 3 * i + 3, k], e[label], atol=1e-15)
        np.testing.assert_allclose(v_l[3 * j : 3 * j + 3, k], -np.asarray(e[label]), atol=1e-15)
    linkage = virtual_linkage(SQUARE)
    assert linkage.rank == 5
    assert not linkage.is_full_rank
    # The self-stress: sides and diagonals in the ratio −1/√2 : 1, which V_L maps to zero.
    stress = linkage.self_stress[:, 0] / linkage.self_stress[4, 0]
    np.testing.assert_allclose(stress, [-1 / np.sqrt(2)] * 4 + [1, 1], atol=1e-12)
    np.testing.assert_allclose(v_l @ stress, 0.0, atol=1e-12)
    # 𝔾 loses one more rank: four z-forces, three equations (f_z, m_x, m_y).
    assert linkage.G_rank == 23


def test_square_rank_deficiency_is_reported():
    with pytest.raises(RankDeficientLinkageError) as excinfo:
        solve_virtual_linkage(SQUARE, np.zeros(6), np.ones(6), np.zeros((4, 3)))
    _exact_message(
        excinfo,
        "V_L has rank 5 < 6 linked pairs: the internal forces of these 4 grasp points are "
        "dependent (6.61); the magnitudes ∝ (f12 -0.707, f23 -0.707, f34 -0.707, "
        "f41 -0.707, f13 +1.000, f24 +1.000) produce no hand force. Link fewer pairs or use "
        "an internal-wrench basis (6.65) instead",
    )
    assert (excinfo.value.rank, excinfo.value.expected) == (5, 6)


def test_square_without_diagonals_still_lacks_vertical_internal_forces():
    with pytest.raises(RankDeficientLinkageError) as excinfo:
        solve_virtual_linkage(
            SQUARE, np.zeros(6), np.ones(4), np.zeros((4, 3)), pairs=linkage_pairs(4)[:4]
        )
    _exact_message(
        excinfo,
        "the grasp description matrix 𝔾 has rank 22 < 6p = 24: (6.57) does not determine "
        "the hand forces of these grasp points",
    )


def test_linkage_forces_are_internal():
    rng = np.random.default_rng(6)
    positions = rng.normal(size=(5, 3))
    t_f, _ = force_transmission_matrices(positions)
    # Each bar pushes its two ends equally and oppositely along their line: no resultant.
    np.testing.assert_allclose(t_f @ virtual_linkage_matrix(positions), 0.0, atol=1e-12)


def test_force_transmission_matches_the_wrench_transform():
    rng = np.random.default_rng(7)
    positions = rng.normal(size=(4, 3))
    f_h, m_h = rng.normal(size=(4, 3)), rng.normal(size=(4, 3))
    t_f, t_m = force_transmission_matrices(positions)
    resultant = t_f @ f_h.ravel() + t_m @ m_h.ravel()  # (6.50)
    expected = wrenches_to_point(
        np.tile(np.eye(3), (4, 1, 1)), positions, np.hstack([f_h, m_h])
    ).sum(axis=0)
    np.testing.assert_allclose(resultant, expected, atol=1e-12)


@pytest.mark.parametrize(
    "positions",
    [TRIANGLE, np.array([[0.3, 0.1, 0.0], [-0.2, 0.3, 0.1], [0.0, -0.3, -0.1], [0.1, 0.0, 0.4]])],
    ids=["triangle", "tetrahedron"],
)
def test_solution_6_57_realises_the_request(positions):
    p = positions.shape[0]
    rng = np.random.default_rng(8)
    applied = rng.normal(size=6)
    n = p * (p - 1) // 2
    magnitudes = rng.uniform(1.0, 5.0, size=n)
    moments = rng.normal(size=(p, 3))
    f_h, m_h = solve_virtual_linkage(positions, applied, magnitudes, moments)
    g = grasp_description_matrix(positions)
    request = np.concatenate([applied, magnitudes, moments.ravel()])
    np.testing.assert_allclose(g @ np.concatenate([f_h.ravel(), m_h.ravel()]), request, atol=1e-10)
    t_f, t_m = force_transmission_matrices(positions)
    np.testing.assert_allclose(t_f @ f_h.ravel() + t_m @ m_h.ravel(), applied, atol=1e-10)
    np.testing.assert_allclose(m_h, moments, atol=1e-12)


def test_bad_inputs():
    with pytest.raises(ShapeError) as excinfo:
        virtual_linkage_matrix(np.zeros((1, 3)))
    _exact_message(excinfo, "positions must have shape (p, 3) with p ≥ 2, got (1, 3)")
    with pytest.raises(ValueError) as excinfo:
        virtual_linkage_matrix([[0, 0, 0], [0, 0, 0], [1, 0, 0]])
    _exact_message(
        excinfo, "grasp points 0 and 1 coincide (0 m apart); e_ij of (6.53) is undefined"
    )
    with pytest.raises(ValueError) as excinfo:
        virtual_linkage_matrix(TRIANGLE, pairs=[(0, 0)])
    _exact_message(excinfo, "pairs[0] = (0, 0) must join two different grasp points in 0 … 2")
    with pytest.raises(ValueError) as excinfo:
        virtual_linkage_matrix(TRIANGLE, pairs=[(0, 1), (1, 0)])
    _exact_message(excinfo, "pairs must not repeat a pair of grasp points, got [(0, 1), (1, 0)]")
    with pytest.raises(ShapeError) as excinfo:
        solve_virtual_linkage(TRIANGLE, np.zeros(6), np.ones(2), np.zeros((3, 3)))
    _exact_message(excinfo, "internal_magnitudes must have shape (3,), got (2,)")
