"""The case studies of §6.2–§6.3 computed with the library: the ``coop-envs report`` job.

Each study builds its inputs from the chapter's definitions, runs the public API and compares
the result with what the chapter prints (where the OCR left it legible). The report is for
people; the same facts are asserted independently by the test suite.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import asdict, dataclass, field

import numpy as np

from coop_envs.cooperation import (
    InternalWrenchBasis,
    load_sharing_inverse,
    sum_matrix,
    team_basis,
    virtual_linkage_matrix,
)
from coop_envs.grasp import (
    Contact,
    ContactModel,
    Grasp,
    first_order_form_closure,
    second_order_form_closure,
)
from coop_envs.spatial import GRAVITY

__all__ = ["CaseStudy", "compute_case_studies", "run_report"]


@dataclass
class CaseStudy:
    """One reproduced result: what the chapter states, what the library computed, and whether
    they agree."""

    section: str
    title: str
    chapter_says: str
    computed: dict = field(default_factory=dict)
    agrees: bool = False
    details: str = ""


def _coefficients(matrix: np.ndarray) -> np.ndarray:
    """The scalar block pattern C of a matrix that equals kron(C, E₆); raises if it does not."""
    coefficients = matrix[::6, ::6]
    if not np.allclose(np.kron(coefficients, np.eye(6)), matrix, atol=1e-12):
        raise AssertionError("matrix is not a Kronecker product with the 6×6 identity")
    return coefficients


def _fraction_text(matrix: np.ndarray) -> str:
    """Rows of a small coefficient matrix as fractions with a denominator up to 24."""
    from fractions import Fraction

    rows = []
    for row in np.atleast_2d(matrix):
        rows.append(
            "[" + ", ".join(str(Fraction(float(v)).limit_denominator(24)) for v in row) + "]"
        )
    return "\n".join(rows)


def _square_gap_functions(a: float) -> Callable[[np.ndarray], np.ndarray]:
    """The exact gap functions (6.18) of the planar square constrained at four edge midpoints."""

    def gaps(x: np.ndarray) -> np.ndarray:
        dx, dy, phi = x
        t, c = np.tan(phi), np.cos(phi)
        return np.array(
            [
                -dx - dy * t - a / c + a,
                dx * t - dy - a / c + a,
                dx + dy * t - a / c + a,
                -dx * t + dy - a / c + a,
            ]
        )

    return gaps


def _jacobian_and_hessians(function, n: int, step: float = 1e-4):
    """Central finite differences of a vector function at 0: Jacobian (c, n), Hessians (c, n, n)."""
    zero = np.zeros(n)
    basis = np.eye(n) * step
    jacobian = np.stack(
        [(function(zero + e) - function(zero - e)) / (2 * step) for e in basis], axis=1
    )
    c = jacobian.shape[0]
    hessians = np.zeros((c, n, n))
    for i in range(n):
        for j in range(n):
            ei, ej = basis[i], basis[j]
            hessians[:, i, j] = (
                function(ei + ej) - function(ei - ej) - function(-ei + ej) + function(-ei - ej)
            ) / (4 * step * step)
    return jacobian, hessians


def _form_closure_square() -> CaseStudy:
    a = 0.05
    jacobian, hessians = _jacobian_and_hessians(_square_gap_functions(a), 3)
    first = first_order_form_closure(jacobian)
    second = second_order_form_closure(jacobian, hessians)
    first_order_expected = np.array([[-1, 0, 0], [0, -1, 0], [1, 0, 0], [0, 1, 0]])
    return CaseStudy(
        section="§6.2.4, (6.17)–(6.20)",
        title="Square constrained at (±a, 0), (0, ±a): form closure",
        chapter_says="not first-order form-closed (δφ free), second-order form-closed",
        computed={
            "gap_jacobian": np.round(jacobian, 9).tolist(),
            "first_order_form_closed": bool(first),
            "second_order_form_closed": bool(second),
        },
        agrees=(not first) and second and np.allclose(jacobian, first_order_expected, atol=1e-8),
        details=f"a = {a} m; ∂ψ/∂(x, y, φ) at 0 = {np.round(jacobian, 6).tolist()} (6.19)",
    )


def _box_contacts(model: ContactModel, r: float, mu: float, gamma: float) -> list[Contact]:
    rotation_1 = np.array([[0.0, 0, 1], [0, 1, 0], [-1, 0, 0]])  # (6.22)
    rotation_2 = np.array([[0.0, 0, -1], [0, -1, 0], [-1, 0, 0]])
    return [
        Contact(rotation=rotation_1, position=[-r, 0, 0], model=model, mu=mu, gamma=gamma),
        Contact(rotation=rotation_2, position=[r, 0, 0], model=model, mu=mu, gamma=gamma),
    ]


def _force_closure_box() -> CaseStudy:
    r, mu, gamma = 0.05, 0.5, 0.01
    results = {}
    for model in (
        ContactModel.SOFT_FINGER,
        ContactModel.POINT_WITH_FRICTION,
        ContactModel.FRICTIONLESS,
    ):
        grasp = Grasp(_box_contacts(model, r, mu, gamma))
        results[model.name] = {
            "grasp_matrix_shape": list(grasp.grasp_matrix.shape),
            "rank": int(np.linalg.matrix_rank(grasp.grasp_matrix)),
            "force_closure": bool(grasp.is_force_closure()),
            "quality": float(grasp.quality()),
        }
    soft_gt = Grasp(_box_contacts(ContactModel.SOFT_FINGER, r, mu, gamma)).grasp_matrix.T
    legible_rows = np.array(  # rows 1–5 and 7–8 of (6.25); its sixth row is garbled in the OCR
        [
            [0, 0, -1, 0, -r, 0],
            [0, 1, 0, 0, 0, -r],
            [1, 0, 0, 0, 0, 0],
            [0, 0, 0, 1, 0, 0],
            [0, 0, -1, 0, r, 0],
            [-1, 0, 0, 0, 0, 0],
            [0, 0, 0, -1, 0, 0],
        ]
    )
    rows_match = np.allclose(soft_gt[[0, 1, 2, 3, 4, 6, 7]], legible_rows)
    agrees = (
        results["SOFT_FINGER"]["force_closure"]
        and not results["POINT_WITH_FRICTION"]["force_closure"]
        and not results["FRICTIONLESS"]["force_closure"]
        and results["SOFT_FINGER"]["quality"] > 0
        and results["POINT_WITH_FRICTION"]["quality"] == 0
        and rows_match
    )
    return CaseStudy(
        section="§6.2.5, (6.22)–(6.30)",
        title="Box held by two opposing fingers (Murray–Li–Sastry Example 5.2)",
        chapter_says=(
            "force-closed with soft fingers; not with point contacts with friction (moment about "
            "x_O uncontrolled); never without friction"
        ),
        computed={"by_model": results, "soft_finger_GT": np.round(soft_gt, 12).tolist()},
        agrees=bool(agrees),
        details=(
            f"r = {r} m, μ = {mu}, γ = {gamma} m; GT of (6.25) rows 1–5, 7–8 "
            f"{'match' if rows_match else 'DO NOT match'}; computed sixth row "
            f"{np.round(soft_gt[5], 6).tolist()} (garbled in the OCR)"
        ),
    )


def _two_arm_pseudo_inverse() -> CaseStudy:
    e = sum_matrix(2)
    pinv = np.linalg.pinv(e)
    null_projector = np.eye(12) - pinv @ e
    basis = InternalWrenchBasis.from_groups(2, [((0,), (1,))])
    pinv_coeff, null_coeff = _coefficients(pinv), _coefficients(null_projector)
    v_coeff = _coefficients(basis.V)
    agrees = (
        np.allclose(pinv_coeff, [[0.5], [0.5]])
        and np.allclose(null_coeff, [[0.5, -0.5], [-0.5, 0.5]])
        and np.allclose(v_coeff, [[-1], [1]])  # (6.46) with ξ = −1, i.e. (6.62)
    )
    return CaseStudy(
        section="§6.3.3, (6.45)–(6.47), (6.62)–(6.64)",
        title="Two arms: pseudo-inverse, null-space projector and the virtual stick",
        chapter_says="E⁺ = ½[E; E], N = ½[[E, −E], [−E, E]], V = [−E; E], F^I = ½(F_O2 − F_O1)",
        computed={
            "E_pinv": pinv_coeff.tolist(),
            "N": null_coeff.tolist(),
            "V": v_coeff.tolist(),
            "Q": _coefficients(basis.Q).tolist(),
        },
        agrees=bool(agrees),
        details="coefficients of kron(C, E₆)",
    )


def _load_sharing() -> CaseStudy:
    weights = np.array([0.7, 0.3])
    inverse = load_sharing_inverse(weights)
    e = sum_matrix(2)
    weight_of_box = np.array([0, 0, GRAVITY * 10.0, 0, 0, 0])  # lifting a 10 kg box [N]
    distribution = (inverse @ weight_of_box).reshape(2, 6)
    agrees = np.allclose(e @ inverse @ e, e) and np.allclose(distribution.sum(0), weight_of_box)
    return CaseStudy(
        section="§6.3.4, (6.48)–(6.49)",
        title="Load sharing λ = (0.7, 0.3) of the lift of a 10 kg object",
        chapter_says="E E^# E = E; the applied wrench is distributed by the λ_j",
        computed={"arm_forces_z_N": distribution[:, 2].round(6).tolist()},
        agrees=bool(agrees),
        details=f"f_z per arm = {distribution[:, 2].round(3).tolist()} N of 98.1 N",
    )


def _basis_study(section, title, says, basis, expected_u) -> CaseStudy:
    u_coeff = _coefficients(basis.U)
    e = sum_matrix(basis.U.shape[0] // 6)
    identity = np.allclose(np.vstack([e, basis.Q]) @ basis.U, np.eye(basis.U.shape[0]))
    agrees = identity and (expected_u is None or np.allclose(u_coeff, expected_u))
    return CaseStudy(
        section=section,
        title=title,
        chapter_says=says,
        computed={
            "labels": list(basis.labels),
            "Q": _coefficients(basis.Q).tolist(),
            "U": u_coeff.tolist(),
        },
        agrees=bool(agrees),
        details=(
            f"U = [E; Q]⁻¹ as coefficients of E₆, columns F^A, {', '.join(basis.labels)}:\n"
            + _fraction_text(u_coeff)
        ),
    )


def _three_arms() -> CaseStudy:
    basis = InternalWrenchBasis.from_groups(3, [((0,), (1,)), ((1,), (2,))])
    printed = np.array([[1, -4, -2], [1, 2, -2], [1, 2, 4]]) / 3.0  # (6.70)
    return _basis_study(
        "§6.3.5, (6.67)–(6.70)",
        "Three arms, internal wrenches F12 and F23",
        "U = ⅓[[E, −4E, −2E], [E, 2E, −2E], [E, 2E, 4E]]",
        basis,
        printed,
    )


def _two_humanoids() -> CaseStudy:
    basis = team_basis([2, 2], order="bottom_up")  # the chapter's order for p = 4
    printed = np.array(  # (6.74), columns F^A, F12, F34, FAB
        [[0.25, -1, 0, -0.5], [0.25, 1, 0, -0.5], [0.25, 0, -1, 0.5], [0.25, 0, 1, 0.5]]
    )
    order = [0] + [1 + basis.labels.index(label) for label in ("12", "34", "AB")]
    study = _basis_study(
        "§6.3.5, (6.71)–(6.74)",
        "Two humanoids (p = 4): F12, F34, FAB",
        "U = [[¼E, −E, 0, −½E], [¼E, E, 0, −½E], [¼E, 0, −E, ½E], [¼E, 0, E, ½E]]",
        basis,
        None,
    )
    study.agrees = study.agrees and bool(np.allclose(_coefficients(basis.U)[:, order], printed))
    return study


def _four_humanoids() -> CaseStudy:
    basis = team_basis([2, 2, 2, 2])
    u = _coefficients(basis.U)
    column = {label: u[:, 1 + i] for i, label in enumerate(basis.labels)}
    # the legible parts of (6.80): first column ⅛ E; the (AB)(CD) column −¼ E for robots A, B
    # and +¼ E for C, D; the AB column ∓½ E on robot A/B arms.
    legible = (
        np.allclose(u[:, 0], 1 / 8)
        and np.allclose(column["(AB)(CD)"], [-0.25] * 4 + [0.25] * 4)
        and np.allclose(column["AB"], [-0.5, -0.5, 0.5, 0.5, 0, 0, 0, 0])
        and np.allclose(column["12"], [-1, 1, 0, 0, 0, 0, 0, 0])
    )
    study = _basis_study(
        "§6.3.5, (6.75)–(6.80)",
        "Four humanoids (p = 8): F(AB)(CD), FAB, FCD, F12, F34, F56, F78",
        "the printed Q and U are garbled; legible: U column 1 = ⅛E, (AB)(CD) column ∓¼E",
        basis,
        None,
    )
    study.agrees = study.agrees and bool(legible)
    return study


def _virtual_linkage() -> CaseStudy:
    triangle = np.array(  # vertices whose edge directions are those of (6.59)
        [[0.0, 0.0, 0.0], [-0.5, -np.sqrt(3) / 2, 0.0], [0.5, -np.sqrt(3) / 2, 0.0]]
    )
    square = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0]])
    rank_triangle = int(np.linalg.matrix_rank(virtual_linkage_matrix(triangle)))
    rank_square = int(np.linalg.matrix_rank(virtual_linkage_matrix(square)))
    return CaseStudy(
        section="§6.3.5, (6.50)–(6.61)",
        title="Virtual linkage: equilateral triangle and square grasps",
        chapter_says="rank V_L = 3 for the triangle (full); 5 for the square (deficient)",
        computed={"rank_triangle": rank_triangle, "rank_square": rank_square},
        agrees=rank_triangle == 3 and rank_square == 5,
        details="the square's six internal forces are dependent: 𝔾 loses rank",
    )


def compute_case_studies() -> list[CaseStudy]:
    """Run every case study of §6.2–§6.3 with the library."""
    return [
        _form_closure_square(),
        _force_closure_box(),
        _two_arm_pseudo_inverse(),
        _load_sharing(),
        _three_arms(),
        _two_humanoids(),
        _four_humanoids(),
        _virtual_linkage(),
    ]


def run_report(json_path: str | None = None) -> int:
    """Print the report; write it as JSON if asked. Returns 0 when every study agrees, else 1."""
    studies = compute_case_studies()
    for study in studies:
        mark = "agrees" if study.agrees else "DISAGREES"
        print(f"{study.section}  {study.title}\n  chapter: {study.chapter_says}\n  result:  {mark}")
        for line in study.details.splitlines():
            print(f"    {line}")
        print()
    n_agree = sum(s.agrees for s in studies)
    print(f"{n_agree} of {len(studies)} case studies agree with the chapter")
    if json_path:
        with open(json_path, "w", encoding="utf-8") as handle:
            json.dump([asdict(s) for s in studies], handle, indent=2, ensure_ascii=False)
        print(f"wrote {json_path}")
    return 0 if n_agree == len(studies) else 1
