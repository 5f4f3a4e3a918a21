"""The code is held to the golden trajectories of ``tests/golden/trajectories.npz``.

They are recorded (``python -m tests.golden.record``) on the commit before a restructuring of
the controller's hot path, and every restructuring is held to them in two ways:

* **Within tolerance, on every machine and every release** (CI's included): the first second
  of each case, sample by sample, within :data:`FIRST_SECOND_ATOL` (1e-7 m and rad for poses,
  joint positions and ZMP margins, 1e-5 N and N·m for the internal wrenches; for the
  environment, 1e-5 on the float32 observations and 1e-6 on the rewards), and each case's
  episode metrics over its whole length (F^I peak and RMS per label, ZMP margins, object
  error, distance, falls) within ±1 % (:data:`METRIC_RTOL`; :data:`METRIC_ATOL` for values
  near zero; flags, counts of none and strings exactly).
* **Bit for bit**, only under the library releases and the CPU that recorded the file (stored
  in it): other releases of MuJoCo, Pinocchio, numpy or scipy, or another CPU, round
  differently, so this half is skipped elsewhere with the versions named.

What the tolerances rest on: the recording of 6ca4784 under MuJoCo 4.1.0 on an AVX2 CPU
against the same commit under MuJoCo 4.2.0 on an AVX-512 CPU differed by at most 1.2e-12 m
in the object pose, 7.3e-9 N in F^I, 1.4e-11 in ``qpos``, 7e-12 m in the margins, 2.4e-7 in
the (float32) observations and 5.4e-11 relative in the metrics, over the whole 3 s. So a
tolerance miss is a change of behaviour, not round-off.

Every case runs in the default test run, CI's included (≈ 2 CPU-minutes in all): a safety
net that is opt-in is off where it matters.
"""

from __future__ import annotations

import functools
import json

import numpy as np
import pytest
from golden import record as golden
from golden.metric_tree import mismatches as metric_mismatches

from coop_envs.envs.config import EnvConfig

GOLDEN = dict(np.load(golden.PATH))
RECORDED = json.loads(str(GOLDEN["versions"]))
SAME_RELEASES = golden.library_versions() == RECORDED

FIRST_SECOND_S = 1.0
FIRST_SECOND_ATOL = {
    "object": 1e-7,  # [m] position, unit quaternion
    "qpos": 1e-7,  # [m, rad]
    "margins": 1e-7,  # [m]
    "internal": 1e-5,  # [N, N·m]
    "observations": 1e-5,  # float32, mixed units of order one
    "rewards": 1e-6,
}

bit_for_bit = pytest.mark.skipif(
    not SAME_RELEASES,
    reason=f"bit for bit holds only for the recording's releases and CPU {RECORDED}, these are "
    f"{golden.library_versions()} (the tolerance tests still ran); re-record on the commit "
    "before a change with python -m tests.golden.record",
)
CORE_CASES = [(n, c) for n in golden.TEAMS for c in golden.CONTROLLERS]


@functools.cache
def _core(n_robots: int, controller: str) -> dict[str, np.ndarray]:
    return golden.record_core(n_robots, controller)


@functools.cache
def _env(n_robots: int) -> dict[str, np.ndarray]:
    return golden.record_env(n_robots)


def _assert_same(name: str, got: np.ndarray) -> None:
    expected = GOLDEN[name]
    assert got.shape == expected.shape, f"{name}: shape {got.shape}, golden {expected.shape}"
    if not np.array_equal(got, expected, equal_nan=True):
        diff = np.abs(np.nan_to_num(got - expected))
        first = np.argwhere(diff > 0)[0]
        raise AssertionError(
            f"{name} differs from the golden run: max |Δ| = {diff.max():.3g}, first at index "
            f"{tuple(first)}"
        )


def _assert_close(name: str, got: np.ndarray, rows: int, atol: float) -> None:
    """The first ``rows`` samples of ``got`` within ``atol`` of the golden ones."""
    expected = GOLDEN[name]
    assert len(got) >= rows and len(expected) >= rows, (
        f"{name}: {len(got)} samples, golden {len(expected)}; the first {rows} are compared"
    )
    assert got.shape[1:] == expected.shape[1:], (
        f"{name}: shape {got.shape}, golden {expected.shape}"
    )
    diff = np.abs(got[:rows] - expected[:rows])
    bad = ~(diff <= atol) & ~(np.isnan(got[:rows]) & np.isnan(expected[:rows]))
    if bad.any():
        first = tuple(np.argwhere(bad)[0])
        raise AssertionError(
            f"{name} leaves the golden run in its first {FIRST_SECOND_S:g} s: max |Δ| = "
            f"{np.nanmax(diff):.3g} > {atol:g}, first at sample {first} "
            f"(got {got[:rows][first]!r}, golden {expected[:rows][first]!r})"
        )


def _core_rows_in_first_second(prefix: str) -> int:
    return int(np.count_nonzero(GOLDEN[f"{prefix}/time"] <= FIRST_SECOND_S + 1e-9))


@pytest.mark.parametrize("n_robots, controller", CORE_CASES)
def test_core_stays_within_tolerance_of_golden_trajectory(n_robots, controller):
    result = _core(n_robots, controller)
    prefix = f"core/{n_robots}r/{controller}"
    rows = _core_rows_in_first_second(prefix)
    assert rows >= 10, f"{prefix}: only {rows} samples in the first second"
    np.testing.assert_allclose(result["time"][:rows], GOLDEN[f"{prefix}/time"][:rows], atol=1e-12)
    for name in ("object", "internal", "qpos", "margins"):
        _assert_close(f"{prefix}/{name}", result[name], rows, FIRST_SECOND_ATOL[name])
    mismatches = metric_mismatches(
        json.loads(str(result["metrics"])), json.loads(str(GOLDEN[f"{prefix}/metrics"]))
    )
    assert not mismatches, f"{prefix} episode metrics beyond tolerance: " + "; ".join(mismatches)


@pytest.mark.parametrize("n_robots", golden.TEAMS)
def test_env_stays_within_tolerance_of_golden_observations_and_rewards(n_robots):
    result = _env(n_robots)
    decisions = round(FIRST_SECOND_S / EnvConfig().decision_period)
    for name, rows in (("observations", decisions + 1), ("rewards", decisions)):
        _assert_close(f"env/{n_robots}r/{name}", result[name], rows, FIRST_SECOND_ATOL[name])


@bit_for_bit
@pytest.mark.parametrize("n_robots, controller", CORE_CASES)
def test_core_reproduces_golden_trajectory_bit_for_bit(n_robots, controller):
    result = _core(n_robots, controller)
    prefix = f"core/{n_robots}r/{controller}"
    for name in ("time", "object", "internal", "qpos", "margins"):
        _assert_same(f"{prefix}/{name}", result[name])
    assert json.loads(str(result["metrics"])) == json.loads(str(GOLDEN[f"{prefix}/metrics"]))


@bit_for_bit
@pytest.mark.parametrize("n_robots", golden.TEAMS)
def test_env_reproduces_golden_observations_and_rewards_bit_for_bit(n_robots):
    result = _env(n_robots)
    for name in ("observations", "rewards"):
        _assert_same(f"env/{n_robots}r/{name}", result[name])


def test_metric_comparison_catches_a_one_percent_change():
    golden_metrics = json.loads(str(GOLDEN["core/2r/symmetry/metrics"]))
    assert metric_mismatches(golden_metrics, golden_metrics) == []
    moved = json.loads(str(GOLDEN["core/2r/symmetry/metrics"]))
    moved["internal"]["team"]["peak_N"] *= 1.011
    assert metric_mismatches(moved, golden_metrics) == [
        "/internal/team/peak_N: "
        f"{moved['internal']['team']['peak_N']!r} against "
        f"{golden_metrics['internal']['team']['peak_N']!r} (±1%)"
    ]
    fallen = json.loads(str(GOLDEN["core/2r/symmetry/metrics"]))
    fallen["robots_metrics"][0]["fell"] = True
    assert metric_mismatches(fallen, golden_metrics) == [
        "/robots_metrics/0/fell: True against False"
    ]


def test_a_recorded_compare_run_is_reproduced():
    """Seed 0 of the recorded ``--compare`` table, two humanoids, straight, symmetry type, 20 s
    (``python -m tests.golden.tables`` re-runs them all)."""
    from golden import tables

    problems, _ = tables.check(2, "straight", "symmetry", 0)
    assert not problems, "the recorded compare run differs: " + "; ".join(problems)
