"""Internal-wrench bases Q, U = [E; Q]^{-1} and V, (6.42)–(6.44), (6.62)–(6.67).

The stacked arm wrenches ``F_O = [F_O1; …; F_Op]`` (6p,) at the object origin O in {W} are
split into the applied wrench ``F^A`` (6,) and ``p − 1`` internal wrenches ``F^I`` (6(p − 1),)
by (6.65)::

    [F^A; F^I] = [E_{6×6p}; Q] F_O,        F_O = U [F^A; F^I],   U = [E_{6×6p}; Q]^{-1}   (6.66)

so ``U = [E^# V]`` with ``E V = 0`` (6.42)–(6.43): the first six columns of U are the generalised
inverse E^# the basis implies, the last ``6(p − 1)`` columns are V.

An internal wrench is defined between two disjoint groups of arms A and B, (6.67), (6.71),
(6.75)–(6.77)::

    F^I_AB = ½ (Σ_{j∈B} F_Oj − Σ_{j∈A} F_Oj)

(the chapter puts the group with the lower arm numbers first, so F^I_12 = ½(F_O2 − F_O1)).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Literal

import numpy as np

from coop_envs._validation import ShapeError, check_finite
from coop_envs.cooperation.load_sharing import check_arm_count, sum_matrix

__all__ = [
    "DependentDefinitionsError",
    "InternalWrenchBasis",
    "InternalWrenchDefinitionError",
    "definition_coefficients",
    "pair_label",
]

Weighting = Literal["half", "balanced"]

# Relative singular-value threshold below which [E; Q] (or the definitions) count as dependent.
_RANK_TOLERANCE = 1e-10


class InternalWrenchDefinitionError(ValueError):
    """Internal-wrench definitions that are malformed or too few for p arms."""


class DependentDefinitionsError(InternalWrenchDefinitionError):
    """Internal-wrench definitions that are linearly dependent; ``dependency`` names the relation.

    For p = 3 with F12, F23, F31 the dependency is ``"F31 = −(F12 + F23)"``.
    """

    def __init__(self, message: str, dependency: str = ""):
        super().__init__(message)
        self.dependency = dependency


def pair_label(tokens_a: Sequence[str], tokens_b: Sequence[str]) -> str:
    """The chapter's label of the internal wrench between two groups: ``"12"``, ``"(AB)(CD)"``.

    A group of one member is written bare, a larger group in parentheses. Tokens longer than one
    character (arm 10 and beyond) are separated by commas so the label stays unambiguous.
    """
    sep = "" if all(len(t) == 1 for t in (*tokens_a, *tokens_b)) else ","

    def part(tokens: Sequence[str]) -> str:
        return tokens[0] if len(tokens) == 1 else "(" + sep.join(tokens) + ")"

    return sep.join((part(tokens_a), part(tokens_b)))


def _check_definitions(p: int, definitions) -> list[tuple[tuple[int, ...], tuple[int, ...]]]:
    checked = []
    for k, definition in enumerate(definitions):
        try:
            group_a, group_b = definition
            group_a, group_b = tuple(group_a), tuple(group_b)
        except (TypeError, ValueError):
            raise InternalWrenchDefinitionError(
                f"definition {k} must be a pair of arm groups (A, B) such as ((0,), (1,)), "
                f"got {definition!r}"
            ) from None
        for name, group in (("A", group_a), ("B", group_b)):
            if not group:
                raise InternalWrenchDefinitionError(
                    f"definition {k}: group {name} is empty; each group needs at least one arm"
                )
            for j in group:
                if isinstance(j, bool) or not isinstance(j, (int, np.integer)):
                    raise InternalWrenchDefinitionError(
                        f"definition {k}: arm indices must be integers, got {j!r} in group {name}"
                    )
                if not 0 <= j < p:
                    raise InternalWrenchDefinitionError(
                        f"definition {k}: arm index {j} out of range for p = {p} arms "
                        f"(valid: 0 … {p - 1}, 0-based)"
                    )
            if len(set(group)) != len(group):
                raise InternalWrenchDefinitionError(
                    f"definition {k}: group {name} = {group} repeats an arm"
                )
        shared = sorted(set(group_a) & set(group_b))
        if shared:
            raise InternalWrenchDefinitionError(
                f"definition {k}: arm {shared[0]} is in both groups A = {group_a} and "
                f"B = {group_b}; the groups must be disjoint"
            )
        checked.append((tuple(int(j) for j in group_a), tuple(int(j) for j in group_b)))
    return checked


def definition_coefficients(p: int, definitions, weighting: Weighting = "half") -> np.ndarray:
    """The per-arm coefficients ``c`` of each definition, ``F^I_k = Σ_j c_kj F_Oj``, (m, p).

    ``Q = c ⊗ E_6``. With ``weighting="half"`` (the chapter's (6.67), (6.71), (6.75)) the
    coefficients are −½ on A and +½ on B. ``weighting="balanced"`` uses ``−|B|/(|A|+|B|)`` on A
    and ``|A|/(|A|+|B|)`` on B: identical for groups of equal size, and for unequal groups it
    keeps ``Σ_j c_kj = 0``, so that zero internal wrenches mean an equal share of the applied
    wrench (E^# = E^+); with "half" an unequal split such as (AB)C gives a non-uniform E^#.

    Raises:
        InternalWrenchDefinitionError: a definition is not a pair of non-empty, disjoint groups
            of arm indices in 0 … p − 1.
    """
    p = check_arm_count(p, 2)
    if weighting not in ("half", "balanced"):
        raise ValueError(f"weighting must be 'half' or 'balanced', got {weighting!r}")
    checked = _check_definitions(p, definitions)
    coefficients = np.zeros((len(checked), p))  # (m, p)
    for k, (group_a, group_b) in enumerate(checked):
        if weighting == "half":
            weight_a = weight_b = 0.5
        else:
            total = len(group_a) + len(group_b)
            weight_a, weight_b = len(group_b) / total, len(group_a) / total
        coefficients[k, list(group_a)] = -weight_a
        coefficients[k, list(group_b)] = weight_b
    return coefficients


def _format_coefficient(value: float) -> str:
    fraction = Fraction(value).limit_denominator(1000)
    if abs(float(fraction) - value) < 1e-9:
        return str(abs(fraction))
    return f"{abs(value):.6g}"


def _format_relation(lhs: str, terms: list[tuple[float, str]]) -> str:
    if not terms:
        return f"{lhs} = 0"
    if len(terms) > 1 and all(abs(c + 1.0) < 1e-9 for c, _ in terms):
        return f"{lhs} = −(" + " + ".join(name for _, name in terms) + ")"
    pieces = []
    for i, (c, name) in enumerate(terms):
        magnitude = _format_coefficient(c)
        body = name if magnitude == "1" else f"{magnitude}·{name}"
        if i == 0:
            pieces.append(("−" if c < 0 else "") + body)
        else:
            pieces.append(("− " if c < 0 else "+ ") + body)
    return f"{lhs} = " + " ".join(pieces)


def _find_dependency(coefficients: np.ndarray, names: Sequence[str]) -> tuple[int, str] | None:
    """The first definition that is a combination of ``E`` and the earlier ones, with the relation.

    Rows are ``[1ᵀ; c]``: the applied wrench (named ``F^A``) comes first, since a definition
    that merely rescales the resultant is no internal wrench either.
    """
    rows = np.vstack([np.ones(coefficients.shape[1]), coefficients])
    all_names = ["F^A", *names]
    for k in range(1, rows.shape[0]):
        basis = rows[:k]
        alpha, *_ = np.linalg.lstsq(basis.T, rows[k], rcond=None)
        residual = np.linalg.norm(basis.T @ alpha - rows[k])
        if residual <= _RANK_TOLERANCE * max(1.0, np.linalg.norm(rows[k])):
            terms = [(float(a), all_names[i]) for i, a in enumerate(alpha) if abs(a) > 1e-9]
            return k - 1, _format_relation(all_names[k], terms)
    return None


@dataclass(frozen=True, eq=False)
class InternalWrenchBasis:
    """An invertible split of the stacked arm wrenches into applied and internal parts, (6.65).

    Attributes:
        Q: the internal-wrench matrix of (6.65), (6(p − 1), 6p).
        labels: one name per internal wrench, e.g. ``("12", "34", "AB")``: 1-based arm numbers
            and robot letters as the chapter prints them.
        p: the number of arms.
        U: ``[E_{6×6p}; Q]^{-1}`` of (6.66), (6p, 6p).
        V: the last 6(p − 1) columns of U, (6p, 6(p − 1)); ``E V = 0`` (6.43).
        sum_inverse: E^#, the first six columns of U, (6p, 6).
        split_matrix: ``[E_{6×6p}; Q]`` (6p, 6p): ``F^AI = split_matrix F_O`` (6.65).
        stick_matrix: ``(Uᵀ)^{-1} = [E; Q]ᵀ`` (6p, 6p): virtual-stick references of (6.87).

    All arrays are read-only. Construct with :meth:`from_groups`, with
    :func:`~coop_envs.cooperation.team.team_basis`, or directly from any Q that makes
    ``[E; Q]`` invertible.

    Raises:
        ShapeError: Q is not (6(p − 1), 6p) with p ≥ 2.
        ValueError: Q is not finite, or labels are not p − 1 distinct non-empty strings.
        DependentDefinitionsError: ``[E; Q]`` is singular.
    """

    Q: np.ndarray
    labels: tuple[str, ...]
    p: int = field(init=False)
    U: np.ndarray = field(init=False, repr=False)
    V: np.ndarray = field(init=False, repr=False)
    sum_inverse: np.ndarray = field(init=False, repr=False)
    split_matrix: np.ndarray = field(init=False, repr=False)
    stick_matrix: np.ndarray = field(init=False, repr=False)
    _index: dict = field(init=False, repr=False)

    def __post_init__(self):
        q = np.array(self.Q, dtype=float)
        if q.ndim != 2 or q.shape[1] % 6 or q.shape[1] < 12 or q.shape[0] != q.shape[1] - 6:
            raise ShapeError(f"Q must have shape (6(p − 1), 6p) with p ≥ 2, got {q.shape}")
        check_finite(q, "Q")
        p = q.shape[1] // 6
        labels = tuple(self.labels)
        if len(labels) != p - 1:
            raise ValueError(
                f"labels must name the p − 1 = {p - 1} internal wrenches, got {len(labels)}"
            )
        if not all(isinstance(label, str) and label for label in labels):
            raise ValueError(f"labels must be non-empty strings, got {labels!r}")
        if len(set(labels)) != len(labels):
            raise ValueError(f"labels must be distinct, got {labels!r}")
        split = np.vstack([sum_matrix(p), q])  # (6p, 6p)
        singular_values = np.linalg.svd(split, compute_uv=False)
        rank = int(np.sum(singular_values > _RANK_TOLERANCE * singular_values[0]))
        if rank < 6 * p:
            raise DependentDefinitionsError(
                f"[E; Q] is singular (rank {rank} of {6 * p}): the rows of Q must be "
                "independent of each other and of E_{6×6p} (6.66)"
            )
        u = np.linalg.inv(split)  # (6p, 6p)
        arrays = {
            "Q": q,
            "U": u,
            "V": u[:, 6:].copy(),
            "sum_inverse": u[:, :6].copy(),
            "split_matrix": split,
            "stick_matrix": split.T.copy(),
        }
        for name, array in arrays.items():
            array.setflags(write=False)
            object.__setattr__(self, name, array)
        object.__setattr__(self, "p", p)
        object.__setattr__(self, "labels", labels)
        object.__setattr__(self, "_index", {label: i for i, label in enumerate(labels)})

    @classmethod
    def from_groups(
        cls,
        p: int,
        definitions,
        labels: Sequence[str] | None = None,
        weighting: Weighting = "half",
    ) -> InternalWrenchBasis:
        """The basis of p − 1 internal wrenches, each defined between two groups of arms.

        Args:
            p: the number of arms.
            definitions: p − 1 pairs ``(A, B)`` of disjoint groups of 0-based arm indices;
                ``((0,), (1,))`` is F^I_12 = ½(F_O2 − F_O1), ``((2,), (0,))`` is F^I_31.
            labels: names of the internal wrenches; by default :func:`pair_label` of the 1-based
                arm numbers (``"12"``, ``"(12)(34)"``).
            weighting: ``"half"`` (the chapter's definition) or ``"balanced"``; see
                :func:`definition_coefficients`.

        Raises:
            InternalWrenchDefinitionError: malformed groups, or fewer than p − 1 definitions.
            DependentDefinitionsError: a definition is a combination of the others (or of the
                applied wrench); the message names the relation, e.g. ``F31 = −(F12 + F23)``.
        """
        definitions = list(definitions)
        coefficients = definition_coefficients(p, definitions, weighting)  # (m, p)
        if labels is None:
            labels = tuple(
                pair_label([str(j + 1) for j in a], [str(j + 1) for j in b]) for a, b in definitions
            )
        labels = tuple(labels)
        if len(labels) != coefficients.shape[0]:
            raise ValueError(
                f"labels must name each of the {coefficients.shape[0]} definitions, "
                f"got {len(labels)}"
            )
        dependency = _find_dependency(coefficients, [f"F{label}" for label in labels])
        if dependency is not None:
            k, relation = dependency
            raise DependentDefinitionsError(
                f"internal-wrench definitions are linearly dependent: {relation}; "
                f"p = {p} arms have p − 1 = {p - 1} independent internal wrenches, "
                f"so drop or replace F{labels[k]}",
                dependency=relation,
            )
        if coefficients.shape[0] < p - 1:
            raise InternalWrenchDefinitionError(
                f"p = {p} arms need p − 1 = {p - 1} internal-wrench definitions "
                f"(6(p − 1) = {6 * (p - 1)} components), got {coefficients.shape[0]}"
            )
        return cls(Q=np.kron(coefficients, np.eye(6)), labels=labels)

    def index(self, label: str) -> int:
        """The position l of the internal wrench ``label``; its components are ``F^I[6l:6l+6]``.

        Raises:
            ValueError: no internal wrench has this label.
        """
        try:
            return self._index[label]
        except (KeyError, TypeError):
            raise ValueError(
                f"no internal wrench is labelled {label!r}; the labels are {self.labels}"
            ) from None

    def component(self, wrench_internal, label: str) -> np.ndarray:
        """The 6D internal wrench ``label`` taken from a stacked F^I of shape (..., 6(p − 1))."""
        stacked = self._last_axis(wrench_internal, 6 * (self.p - 1), "wrench_internal")
        i = self.index(label)
        return stacked[..., 6 * i : 6 * i + 6]

    def _last_axis(self, value, size: int, name: str) -> np.ndarray:
        array = np.asarray(value, dtype=float)
        if array.ndim == 0 or array.shape[-1] != size:
            raise ShapeError(
                f"{name} must have shape ({size},) or (..., {size}) for p = {self.p} arms, "
                f"got {array.shape}"
            )
        return array

    def wrench_ai(self, wrench_arms) -> np.ndarray:
        """``F^AI = [F^A; F^I] = [E; Q] F_O``, (6.65); F_O of shape (..., 6p) → (..., 6p)."""
        stacked = self._last_axis(wrench_arms, 6 * self.p, "wrench_arms")
        return stacked @ self.split_matrix.T

    def split(self, wrench_arms) -> tuple[np.ndarray, np.ndarray]:
        """``(F^A, F^I)`` of the stacked arm wrenches F_O (..., 6p), (6.65).

        Returns:
            F^A (..., 6) [N, N·m] and F^I (..., 6(p − 1)) stacked in the order of ``labels``.
        """
        ai = self.wrench_ai(wrench_arms)
        return ai[..., :6], ai[..., 6:]

    def compose(self, wrench_applied, wrench_internal) -> np.ndarray:
        """``F_O = E^# F^A + V F^I = U [F^A; F^I]``, (6.42); the inverse of :meth:`split`."""
        applied = self._last_axis(wrench_applied, 6, "wrench_applied")
        internal = self._last_axis(wrench_internal, 6 * (self.p - 1), "wrench_internal")
        return applied @ self.sum_inverse.T + internal @ self.V.T

    def displacement_ai(self, displacement_arms) -> np.ndarray:
        """``δX^AI = Uᵀ δX_O``, (6.82): stacked virtual-stick-tip displacements (..., 6p) mapped
        to the object displacement δX^A and the relative displacements δX^I."""
        stacked = self._last_axis(displacement_arms, 6 * self.p, "displacement_arms")
        return stacked @ self.U

    def stick_displacements(self, displacement_ai) -> np.ndarray:
        """``δX_O = (Uᵀ)^{-1} δX^AI``, (6.87): the inverse of :meth:`displacement_ai`."""
        stacked = self._last_axis(displacement_ai, 6 * self.p, "displacement_ai")
        return stacked @ self.stick_matrix.T
