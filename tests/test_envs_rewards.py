"""Reward terms: each one-line term against hand-computed numbers, mixing and weighting."""

import math

import numpy as np
import pytest

from coop_envs.envs import rewards as R
from coop_envs.envs.config import EnvConfig


def test_terms_by_hand():
    assert R.tracking(0.05, 0.05) == pytest.approx(math.exp(-1.0))
    assert R.tracking(0.0, 0.05) == 1.0
    np.testing.assert_allclose(
        R.internal_spike(np.array([[10.0, 70.0], [5.0, 45.0]]), 20, 50), [0, -1]
    )
    rate = R.internal_rate(np.array([[0.0], [10.0], [40.0]]), 0.005, 2000.0)
    np.testing.assert_allclose(rate, [-3.0])  # 30 N in 5 ms against 2000 N/s
    np.testing.assert_allclose(
        R.zmp_margin(np.array([0.06, 0.015, 0.0, -0.015, -1.0]), 0.03, 10.0),
        [1.0, 0.5, 0.0, -5.0, -10.0],
    )
    np.testing.assert_array_equal(R.fall(np.array([True, False])), [-1.0, 0.0])
    np.testing.assert_allclose(R.effort(np.array([[1.0, 0.0], [0.5, 0.5]])), [-0.5, -0.25])


def test_reward_terms_mix_team_and_individual():
    cfg = EnvConfig(team_ratio=0.25, internal_spike_weight=2.0, fall_weight=10.0)
    # labels of the 2-robot basis (F12, F34, FAB): robot 0's own labels are F12 (0) and FAB
    # (2), robot 1's F34 (1) and FAB
    force_error = np.array([[0.0, 0.0, 0.0], [70.0, 20.0, 45.0]])  # spike: -1, 0, -0.5
    x = R.RewardInput(
        position_error=0.0,
        force_error=force_error,
        margins=np.array([[0.03, np.nan]]),
        fell=np.array([False, True]),
        actions=np.zeros((2, 22)),
    )
    terms = R.reward_terms(x, cfg, np.array([[0, 2], [1, 2]]))
    assert set(terms) == set(R.TERMS)
    # individual: the worst of the robot's own labels (F12 for robot 0, FAB for robot 1)
    np.testing.assert_allclose(
        terms["internal_spike"], 2.0 * np.array([0.75 * -1 + 0.25 * -1, 0.75 * -0.5 + 0.25 * -1])
    )
    np.testing.assert_allclose(terms["fall"], 10.0 * np.array([0.25 * -1, 0.75 * -1 + 0.25 * -1]))
    # robot 1 had no valid ZMP in the step: 0; team: the mean
    np.testing.assert_allclose(terms["zmp_margin"], 0.5 * np.array([0.75 + 0.25 * 0.5, 0.25 * 0.5]))
    np.testing.assert_allclose(terms["tracking"], [1.0, 1.0])
    np.testing.assert_allclose(terms["effort"], [0.0, 0.0])


def test_spike_power_weighs_the_highest_spike():
    # exceedances of 30 N and 10 N above a 20 N band, scale 10 N: 3 and 1 linear, 9 and 1
    # squared; power 1 is the linear term bit for bit
    error = np.array([[50.0, 30.0], [10.0, 5.0]])
    np.testing.assert_array_equal(R.internal_spike(error, 20, 10, 2.0), [-9.0, -1.0])
    np.testing.assert_array_equal(
        R.internal_spike(error, 20, 10, 1.0), R.internal_spike(error, 20, 10)
    )
    cfg = EnvConfig(internal_spike_power=2.0, internal_scale=10.0, internal_deadband=20.0)
    x = R.RewardInput(
        position_error=0.0,
        force_error=np.array([[0.0, 0.0, 0.0], [50.0, 20.0, 30.0]]),  # squared: -9, 0, -1
        margins=np.array([[0.03, 0.03]]),
        fell=np.array([False, False]),
        actions=np.zeros((2, 22)),
    )
    terms = R.reward_terms(x, cfg, np.array([[0, 2], [1, 2]]))
    # team_ratio 0.5: robot 0 (0.5·(−9) + 0.5·(−9)), robot 1 (0.5·(−1) + 0.5·(−9))
    np.testing.assert_allclose(terms["internal_spike"], [-9.0, -5.0])


@pytest.mark.parametrize("power", [0.5, float("nan"), "2"])
def test_spike_power_below_one_is_refused(power):
    with pytest.raises(ValueError, match="internal_spike_power must be a finite number ≥ 1"):
        EnvConfig(internal_spike_power=power)


def test_the_terms_of_many_teams_are_each_teams_own_bit_for_bit():
    """team_reward_terms reduces over each team's robots and labels only: k random teams at
    once (NaN margins, falls, spikes above the band) equal each team's reward_terms alone."""
    rng = np.random.default_rng(3)
    k, K, L, n = 7, 4, 3, 2
    cfg = EnvConfig(team_ratio=0.3, internal_spike_power=2.0)
    margins = rng.uniform(-0.05, 0.05, (k, K, n))
    margins[rng.uniform(size=margins.shape) < 0.2] = np.nan
    teams = R.RewardInput(
        position_error=rng.uniform(0.0, 0.2, k),
        force_error=rng.uniform(0.0, 200.0, (k, K + 1, L)),
        margins=margins,
        fell=rng.uniform(size=(k, n)) < 0.3,
        actions=rng.uniform(-1.0, 1.0, (k, n, 22)),
    )
    own = np.array([[0, 2], [1, 2]])
    together = R.reward_terms(teams, cfg, own)
    for b in range(k):
        alone = R.reward_terms(
            R.RewardInput(
                float(teams.position_error[b]),
                *(None if field is None else field[b] for field in teams[1:]),
            ),
            cfg,
            own,
        )
        for term in R.TERMS:
            np.testing.assert_array_equal(together[term][b], alone[term], err_msg=term)


def test_the_moment_term_of_carry_v2():
    """``internal_moment`` (v2 only): the spike shape on ‖m^I − m^I,des‖ with its own dead band
    and scale, mixed like the spike term; v1's terms are as they were and need no moments."""
    cfg = EnvConfig(version=2, team_ratio=0.25, internal_moment_weight=3.0)
    x = R.RewardInput(
        position_error=0.0,
        force_error=np.zeros((2, 3)),
        margins=np.array([[0.03, 0.03]]),
        fell=np.array([False, False]),
        actions=np.zeros((2, 22)),
        moment_error=np.array([[30.0, 5.0, 15.0]]),  # (30 − 10)/10 = 2, 0, 0.5 over the band
    )
    own = np.array([[0, 2], [1, 2]])
    terms = R.reward_terms(x, cfg, own)
    assert tuple(terms) == R.TERMS_V2
    # robot 0: own worst −2, team worst −2; robot 1: own worst −0.5, team −2
    np.testing.assert_allclose(terms["internal_moment"], 3.0 * np.array([-2.0, -0.875]))
    v1 = R.reward_terms(x._replace(moment_error=None), EnvConfig(team_ratio=0.25), own)
    assert tuple(v1) == R.TERMS
    with pytest.raises(ValueError, match=r"needs RewardInput\.moment_error"):
        R.reward_terms(x._replace(moment_error=None), cfg, own)


def test_episode_max_charges_only_a_new_maximum():
    """internal_spike_mode "episode_max": a step below the episode's running maximum costs
    nothing, a new maximum costs the rise of g = ((e − d)⁺/s)^p, individual over the robot's
    own labels and team over all."""
    cfg = EnvConfig(
        internal_spike_mode="episode_max",
        internal_spike_power=2.0,
        internal_scale=10.0,
        internal_deadband=20.0,
        team_ratio=0.5,
    )
    own = np.array([[0, 2], [1, 2]])

    def spike(before, step):
        x = R.RewardInput(
            position_error=0.0,
            force_error=np.vstack([np.zeros(3), step]),
            margins=np.full((len(step), 2), 0.03),
            fell=np.array([False, False]),
            actions=np.zeros((2, 22)),
            force_error_max=np.array(before, dtype=float),
        )
        return R.reward_terms(x, cfg, own)["internal_spike"]

    # labels F12, F34, FAB: the running maxima 40, 25, 30 N: g = 4, 0.25, 1
    before = [40.0, 25.0, 30.0]
    np.testing.assert_array_equal(spike(before, np.array([[35.0, 20.0, 10.0]])), [0.0, 0.0])
    # F34 rises to 40 N (g 4): robot 1's own worst goes from 1 to 4; the team's stays 4
    np.testing.assert_allclose(spike(before, np.array([[0.0, 40.0, 0.0]])), [0.0, -1.5])
    # FAB rises to 50 N (g 9), the maximum of this step's two periods: both robots' own and
    # the team's worst go to 9
    step = np.array([[0.0, 0.0, 50.0], [0.0, 0.0, 45.0]])
    np.testing.assert_allclose(spike(before, step), [-5.0, -6.5])
    with pytest.raises(ValueError, match=r"needs RewardInput\.force_error_max"):
        R.reward_terms(
            R.RewardInput(0.0, np.zeros((2, 3)), np.zeros((1, 2)), np.zeros(2, bool), None),
            cfg,
            own,
        )
    with pytest.raises(ValueError, match=r"internal_spike_mode must be one of \['step', "):
        EnvConfig(internal_spike_mode="max")
