"""Termination reasons and their order."""

from types import SimpleNamespace

import numpy as np

from coop_envs.envs.termination import termination_reason


def _record(**changes):
    base = {
        "unstable": None,
        "internal": np.zeros(18),
        "soles": np.zeros((2, 2, 3)),
        "fell": np.zeros(2, dtype=bool),
    }
    return SimpleNamespace(**{**base, **changes})


def test_reasons():
    assert termination_reason(_record(), 100.0) is None
    overloaded = np.zeros(18)
    overloaded[12:15] = [0.0, 80.0, 80.0]  # ‖f^I_AB‖ = 113 N
    assert termination_reason(_record(internal=overloaded), 100.0) == "grasp_overload"
    assert termination_reason(_record(internal=overloaded), 120.0) is None
    fell = np.array([False, True])
    assert termination_reason(_record(fell=fell, internal=overloaded), 100.0) == "fall: humanoid_1"
    assert termination_reason(_record(fell=np.ones(2, bool)), 1.0) == "fall: humanoid_0, humanoid_1"
    nan = np.full(18, np.nan)
    assert termination_reason(_record(internal=nan), 1.0) == "unstable: non-finite measurement"
    unstable = _record(unstable="MuJoCo warning mjWARN_BADQACC", fell=fell)
    assert termination_reason(unstable, 1.0) == "unstable: MuJoCo warning mjWARN_BADQACC"
