"""The natural internal-wrench basis of a team of robots, (6.62)–(6.80).

Robots are lettered A, B, C, … and their arms numbered robot by robot from 1 (code: 0-based
arm indices in the same order). The basis is built by recursive bisection:

* robot tier: the robots are split into a first half (⌈n/2⌉ robots) and a second half, one
  internal wrench is defined between the two halves, and each half is split again until single
  robots remain. Four robots give (AB)(CD), then AB and CD, as (6.75)–(6.77);
* arm tier: the arms of each robot are bisected the same way. Two arms give 12, 34, … as (6.67).

Every split of n members into two groups adds one definition, so a team of p arms gets exactly
p − 1 independent internal wrenches. Each definition is F^I = ½(Σ second half − Σ first half),
(6.71), (6.75) (or its ``"balanced"`` variant, see
:func:`~coop_envs.cooperation.internal_basis.definition_coefficients`).

The chapter orders its two printed bases differently, so the order is a parameter:

* ``order="top_down"`` (default): robot tier first, coarse to fine, then the arm tier. Four
  humanoids give (AB)(CD), AB, CD, 12, 34, 56, 78: the basis of (6.78)–(6.80).
* ``order="bottom_up"``: arm tier first, then the robot tier, fine to coarse. Two humanoids give
  12, 34, AB: the basis of (6.72)–(6.74).

Within a tier, wrenches at the same depth keep robot order, left to right.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Sequence
from typing import Literal

import numpy as np

from coop_envs.cooperation.internal_basis import InternalWrenchBasis, Weighting, pair_label

__all__ = ["TeamDefinition", "team_basis", "team_definitions"]

Order = Literal["top_down", "bottom_up"]

# (depth, group A arm indices, group B arm indices, label)
TeamDefinition = tuple[int, tuple[int, ...], tuple[int, ...], str]


def _bisections(members: Sequence[int]) -> list[tuple[int, tuple[int, ...], tuple[int, ...]]]:
    """Breadth-first list of (depth, first half, second half) of the recursive bisection."""
    out = []
    queue = deque([(0, tuple(members))])
    while queue:
        depth, group = queue.popleft()
        if len(group) < 2:
            continue
        half = math.ceil(len(group) / 2)
        first, second = group[:half], group[half:]
        out.append((depth, first, second))
        queue.append((depth + 1, first))
        queue.append((depth + 1, second))
    return out


def _robot_letter(index: int) -> str:
    return chr(ord("A") + index)


def _check_team(arms_per_robot) -> list[int]:
    try:
        counts = list(arms_per_robot)
    except TypeError:
        raise ValueError(
            f"arms_per_robot must be a sequence of arm counts such as [2, 2], "
            f"got {arms_per_robot!r}"
        ) from None
    if not counts:
        raise ValueError("arms_per_robot must name at least one robot, got an empty sequence")
    for r, n in enumerate(counts):
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
            raise ValueError(
                f"arms_per_robot[{r}] must be an integer ≥ 1 (arms of robot "
                f"{_robot_letter(r) if r < 26 else r}), got {n!r}"
            )
    if len(counts) > 26:
        raise ValueError(f"at most 26 robots are supported (robot letters A–Z), got {len(counts)}")
    if sum(counts) < 2:
        raise ValueError(
            f"a team needs at least 2 arms in total for an internal wrench, got {sum(counts)}"
        )
    return [int(n) for n in counts]


def team_definitions(arms_per_robot: Sequence[int], order: Order = "top_down") -> list:
    """The internal-wrench definitions of a team, in basis order.

    Args:
        arms_per_robot: number of arms of each robot, robot A first, e.g. ``[2, 2]``.
        order: ``"top_down"`` or ``"bottom_up"`` (see the module docstring).

    Returns:
        p − 1 tuples ``(depth, A, B, label)``: the bisection depth within its tier, the two
        groups of 0-based arm indices, and the chapter's label (``"12"``, ``"AB"``, ``"(AB)(CD)"``).

    Raises:
        ValueError: a count is not a positive integer, there are more than 26 robots, or the
            team has fewer than 2 arms.
    """
    counts = _check_team(arms_per_robot)
    if order not in ("top_down", "bottom_up"):
        raise ValueError(f"order must be 'top_down' or 'bottom_up', got {order!r}")
    starts = np.concatenate([[0], np.cumsum(counts)]).astype(int)
    arms_of = [tuple(range(starts[r], starts[r + 1])) for r in range(len(counts))]

    robot_tier = []
    for depth, first, second in _bisections(range(len(counts))):
        group_a = tuple(j for r in first for j in arms_of[r])
        group_b = tuple(j for r in second for j in arms_of[r])
        label = pair_label([_robot_letter(r) for r in first], [_robot_letter(r) for r in second])
        robot_tier.append((depth, group_a, group_b, label))

    arm_tier = []
    for arms in arms_of:
        for depth, first, second in _bisections(arms):
            label = pair_label([str(j + 1) for j in first], [str(j + 1) for j in second])
            arm_tier.append((depth, first, second, label))

    # sorted() is stable, also with reverse=True: equal depths keep breadth-first order.
    tiers = (robot_tier, arm_tier) if order == "top_down" else (arm_tier, robot_tier)
    reverse = order == "bottom_up"
    return [d for tier in tiers for d in sorted(tier, key=lambda d: d[0], reverse=reverse)]


def team_basis(
    arms_per_robot: Sequence[int],
    order: Order = "top_down",
    weighting: Weighting = "half",
) -> InternalWrenchBasis:
    """The internal-wrench basis of a team of robots; see the module docstring.

    ``team_basis([2, 2], order="bottom_up")`` is (6.72)–(6.74), ``team_basis([2, 2, 2, 2])`` is
    (6.78)–(6.80) and ``team_basis([2])`` the dual-arm virtual stick (6.64). Three one-armed
    robots give (AB)C and AB; the chapter's F12, F23 of (6.68) come from
    :meth:`InternalWrenchBasis.from_groups` instead.

    Args:
        arms_per_robot: number of arms of each robot, robot A first.
        order: ``"top_down"`` (default) or ``"bottom_up"``.
        weighting: ``"half"`` (the chapter's ½(Σ_B − Σ_A), default) or ``"balanced"``.
    """
    definitions = team_definitions(arms_per_robot, order)
    p = sum(int(n) for n in arms_per_robot)
    return InternalWrenchBasis.from_groups(
        p,
        [(a, b) for _, a, b, _ in definitions],
        labels=[label for *_, label in definitions],
        weighting=weighting,
    )
