"""The whole-body controller closes the grasp: measured squeeze, held box, standing robot."""

import numpy as np
import pytest

from coop_envs.dualarm.controller import ControllerConfig
from coop_envs.dualarm.episode import EpisodeConfig, ShakeEpisode, randomisation, summarise


@pytest.fixture(scope="module")
def grasp_run():
    episode = ShakeEpisode(EpisodeConfig(seed=None, squeeze=10.0))
    records = [episode.period() for _ in range(150)]  # 0.3 s: the squeeze phase
    return episode, records


def test_palms_reach_the_squeeze_setpoint(grasp_run):
    episode, records = grasp_run
    assert episode.end_reason is None
    normal = np.array([r.palm_wrench_sensor[:, 2] for r in records[-25:]])
    assert np.allclose(normal.mean(axis=0), 10.0, atol=0.5)


def test_wrist_ft_measures_the_palm_contact(grasp_run):
    episode, _ = grasp_run
    truth = episode.scene.palm_contact(episode.data).wrench
    measured = episode.readout.read(episode.data).hand_wrench[0]
    assert np.allclose(measured[:, :3], truth[:, :3], atol=0.3)


def test_box_and_robot_stay_put_while_squeezing(grasp_run):
    episode, records = grasp_run
    metrics = summarise(episode, records)
    assert max(r.position_error for r in records) < 2e-3
    assert metrics["com_error_max_m"] < 1e-3
    assert not metrics["fell"] and not metrics["dropped"]


def test_randomisation_is_in_the_issue_ranges():
    draws = np.array([randomisation(s) for s in range(50)])
    assert np.all((draws[:, 0] >= 0.9) & (draws[:, 0] <= 1.1))
    assert np.all((draws[:, 1] >= 0.8) & (draws[:, 1] <= 1.2))


def test_bad_gains_are_refused():
    with pytest.raises(ValueError, match="squeeze must be a finite number ≥ 0, got -1"):
        ControllerConfig(squeeze=-1)
