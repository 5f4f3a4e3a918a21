"""The code is held to the golden trajectories of ``tests/golden/trajectories.npz``.

They were recorded (``python -m tests.golden.record``) on the commit before the controller's
hot path was restructured for speed; every restructuring since must reproduce them bit for
bit: same object poses, internal wrenches, joint positions, ZMP margins and metrics of the
analytic controllers (2 and 4 humanoids, all three controllers, 3 s; four humanoids under
leader_follower and position_only with ``COOP_ENVS_SLOW=1`` only), and the same observations
and rewards of the environment under random residual actions.

Bit for bit holds for the library releases and the CPU that recorded them (stored in the
file): under other releases of MuJoCo, Pinocchio, numpy or scipy, or on another CPU, the tests
are skipped with the versions named, and the file is re-recorded on the old commit with those
releases, on that machine.
"""

from __future__ import annotations

import json
import os

import numpy as np
import pytest
from golden import record as golden

GOLDEN = dict(np.load(golden.PATH))
RECORDED = json.loads(str(GOLDEN["versions"]))
pytestmark = pytest.mark.skipif(
    golden.library_versions() != RECORDED,
    reason=f"golden trajectories recorded with {RECORDED}, these are "
    f"{golden.library_versions()}: re-record them (python -m tests.golden.record) on the "
    "commit before the change, with these releases",
)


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


# Four humanoids under the two other controllers run only with COOP_ENVS_SLOW=1 (≈ 15 s each):
# their code paths are the two-humanoid cases', and four humanoids are covered by symmetry.
SLOW = pytest.mark.skipif(
    os.environ.get("COOP_ENVS_SLOW") != "1", reason="slow (~15 s): set COOP_ENVS_SLOW=1"
)
CORE_CASES = [
    pytest.param(n, c, marks=[SLOW] if n == 4 and c != "symmetry" else [])
    for n in golden.TEAMS
    for c in golden.CONTROLLERS
]


@pytest.mark.parametrize("n_robots, controller", CORE_CASES)
def test_core_reproduces_golden_trajectory(n_robots, controller):
    result = golden.record_core(n_robots, controller)
    prefix = f"core/{n_robots}r/{controller}"
    for name in ("object", "internal", "qpos", "margins"):
        _assert_same(f"{prefix}/{name}", result[name])
    assert json.loads(str(result["metrics"])) == json.loads(str(GOLDEN[f"{prefix}/metrics"]))


@pytest.mark.parametrize("n_robots", golden.TEAMS)
def test_env_reproduces_golden_observations_and_rewards(n_robots):
    result = golden.record_env(n_robots)
    for name in ("observations", "rewards"):
        _assert_same(f"env/{n_robots}r/{name}", result[name])
