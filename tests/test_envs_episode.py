"""Episode metrics from the control periods of a CarryCore (coop_envs.envs.episode)."""

import numpy as np
import pytest

from coop_envs.envs.config import EnvConfig
from coop_envs.envs.core import CarryCore
from coop_envs.envs.episode import SETTLE_S, EpisodeLog, episode_metrics

PERIODS = 80  # 0.4 s: 20 periods after the settle time


@pytest.fixture(scope="module")
def episode():
    core = CarryCore(EnvConfig(decision_period=0.005, max_cycles=PERIODS))
    log = EpisodeLog(core)
    core.reset(np.random.default_rng(2))
    for _ in range(PERIODS):
        core.control_step()
    return core, log


def test_log_holds_every_period_and_the_true_object_pose(episode):
    core, log = episode
    assert len(log.records) == len(log.positions) == len(log.rotations) == PERIODS
    np.testing.assert_array_equal(log.positions[-1], core.data.xpos[core.object_body])
    assert log.records[-1].time == pytest.approx(PERIODS * 0.005)


def test_metrics_count_from_the_settle_time(episode):
    core, log = episode
    result = episode_metrics(core, log, spike_threshold=5.0, record=True)
    first = round(SETTLE_S / 0.005)  # the first period that ends after 0.3 s is index 60
    settled = log.records[first:]
    assert all(r.time > SETTLE_S for r in settled) and log.records[first - 1].time <= SETTLE_S
    margins = np.array([r.margins for r in settled])
    for i, robot in enumerate(result["robots_metrics"]):
        assert robot["zmp_margin_min_m"] == np.nanmin(margins[:, i])
        assert robot["fell"] is False and robot["time_of_fall_s"] is None
    label = core.basis.labels.index("12")
    desired = core.internal_desired[6 * label : 6 * label + 3]
    force_error = [np.linalg.norm(r.internal[6 * label : 6 * label + 3] - desired) for r in settled]
    assert result["internal"]["12"]["peak_N"] == pytest.approx(max(force_error), rel=1e-12)
    team_peak = result["internal"]["team"]["peak_N"]
    assert team_peak == max(result["internal"][name]["peak_N"] for name in core.basis.labels)
    series = result["series"]
    assert series["t"].shape == (PERIODS,) and series["internal"].shape == (PERIODS, 18)
    assert np.isnan(series["zmp_bounds_x"][:first]).all()
    assert result["sim_s"] == pytest.approx(0.4) and result["unstable"] is False


def test_bad_arguments_are_explained(episode):
    core, log = episode
    with pytest.raises(ValueError, match="spike_threshold must be a positive force"):
        episode_metrics(core, log, spike_threshold=0.0)
    empty = EpisodeLog(CarryCore(EnvConfig()))
    with pytest.raises(ValueError, match="the log holds no control period"):
        episode_metrics(empty.core, empty)
