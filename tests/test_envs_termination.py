"""Termination reasons and their order."""

from types import SimpleNamespace

import numpy as np

from coop_envs.envs.termination import episode_end, episode_ends, termination_reason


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


def test_episode_ends_of_many_records_equal_one_at_a_time():
    """The batch's one-pass check gives every record the reason episode_end gives it alone:
    each reason, the moment limit of carry_v2 only, NaN and inf, and a record with none."""
    overloaded = np.zeros(18)
    overloaded[12:15] = [0.0, 80.0, 80.0]  # ‖f^I_AB‖ = 113 N
    twisted = np.zeros(18)
    twisted[15:18] = [0.0, 0.0, 30.0]  # ‖m^I_AB‖ = 30 N·m
    soles = np.zeros((2, 2, 3))
    soles[1, 0, 2] = np.inf
    records = [
        _record(),
        _record(internal=overloaded),
        _record(internal=twisted),
        _record(fell=np.array([False, True])),
        _record(internal=np.full(18, np.nan)),
        _record(soles=soles),
        _record(unstable="MuJoCo warning mjWARN_BADQACC"),
        _record(internal=overloaded * 0.5),
    ]
    for version in (1, 2):
        config = SimpleNamespace(
            version=version, max_internal_force=100.0, max_internal_moment=20.0
        )
        expected = [episode_end(r, config) for r in records]
        assert episode_ends(records, config) == expected
        assert (expected[2] == "grasp_overload") == (version == 2)
        assert episode_ends(records[:1], config) == [None]
        assert episode_ends([], config) == []
