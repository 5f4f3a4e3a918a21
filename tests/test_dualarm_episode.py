"""The §6.5 outcome: the squeeze holds the box through the whole shake; without it, friction
below the controller's cone does not lift the box ("not lifted"), while the same friction with
the squeeze does; the slip metric sees the palms turn about the contact normal.

The runs are those of ``python -m baselines.shake`` (2 ms control period, 1.2 s per shake),
one seed each; docs/dualarm.md "Results" has the numbers these bounds come from.
"""

import mujoco
import numpy as np
import pytest

from coop_envs.dualarm.episode import EpisodeConfig, ShakeEpisode, run_shake
from coop_envs.dualarm.scene import ShakeSceneConfig
from coop_envs.dualarm.trajectory import ShakeTrajectory


def _config(squeeze: float, seed: int | None = 0, palm_friction: float = 0.5) -> EpisodeConfig:
    return EpisodeConfig(
        seed=seed,
        squeeze=squeeze,
        trajectory=ShakeTrajectory((0.0, 0.0, 0.0), shake_duration=1.2),
        scene=ShakeSceneConfig(n_substeps=2, palm_friction=palm_friction),
    )


def _risen(records, t: float) -> float:
    """How far the box centre has risen by time ``t`` [s] [m]."""
    return next(r for r in records if r.t >= t - 1e-9).position[2] - records[0].position[2]


def test_squeeze_10_holds_the_box_through_the_shake():
    """Seed 0 (μ 0.454, mass 0.514 kg): completes with 1.52 / 1.50 mm of slip, 3.9 mrad of
    turn, object error 2.0 mm and 0.020 rad. Bounds: the issue's 2 mm, 1 cm and 0.05 rad, the
    turn at 1.5× the measured."""
    metrics, records = run_shake(_config(10.0))
    assert metrics["completed"], metrics["end_reason"]
    assert metrics["duration_s"] == pytest.approx(metrics["planned_duration_s"], abs=0.01)
    assert max(metrics["slip_max_m"].values()) <= 2e-3
    assert max(metrics["slip_rotation_max_rad"].values()) <= 6e-3
    assert metrics["object_position_error_max_m"] <= 1e-2
    assert metrics["object_orientation_error_max_rad"] <= 0.05
    assert _risen(records, 0.8) == pytest.approx(0.02, abs=2e-3)


def test_the_slip_metric_sees_a_turn_about_the_contact_normal():
    """Turn the box by 10 mrad about the palms' common normal (the world y axis through its
    centre): the palm centres stay where they were on the faces, so the translation slip is
    (nearly) zero and only the rotation shows it."""
    episode = ShakeEpisode(_config(10.0))
    episode.t = 0.5  # after t_grasp: the slip counts
    data, scene = episode.data, episode.scene
    quat = np.zeros(4)
    mujoco.mju_axisAngle2Quat(quat, np.array([0.0, 1.0, 0.0]), 0.01)
    data.qpos[scene.object_qpos.start + 3 : scene.object_qpos.stop] = quat
    mujoco.mj_forward(scene.model, data)
    record = episode._record(episode.reference(), None, 0.0)
    assert np.allclose(record.slip_rotation, 0.01, atol=2e-4)
    assert np.all(record.slip < 1e-4)


def test_without_the_squeeze_friction_below_the_cone_does_not_lift_the_box():
    """Squeeze 0 N: the palm QP plans the least normal force its cone (μ̂/√2 = 0.354 per axis)
    allows; with a real μ of 0.33 that is too little, the palms slide 22 mm up the box, which
    stays on its support: "not lifted" at t_lift (the μ-pyramid cone failed so at the issue's
    seeds 0, 2, 3 and 4; the inscribed one holds them, docs/dualarm.md "Results")."""
    metrics, records = run_shake(_config(0.0, seed=None, palm_friction=0.33))
    assert metrics["end_reason"] == "not lifted"
    assert metrics["not_lifted"] and not metrics["dropped"]
    assert metrics["duration_s"] == pytest.approx(0.8, abs=0.01)
    assert abs(_risen(records, 0.8)) < 1e-3
    assert min(metrics["slip_max_m"].values()) > 0.01


def test_with_the_squeeze_the_same_friction_lifts_and_holds_the_box():
    """The same μ 0.33 with the 10 N squeeze: lifted 2 cm, and held once the support has
    dropped away (to the end of the hold, 1.2 s; the whole shake slips 13.7 mm there)."""
    metrics, records = run_shake(_config(10.0, seed=None, palm_friction=0.33), stop_after=1.2)
    assert metrics["completed"], metrics["end_reason"]
    assert _risen(records, 0.8) == pytest.approx(0.02, abs=2e-3)
    assert _risen(records, 1.2) == pytest.approx(0.02, abs=2e-3)
    assert max(metrics["slip_max_m"].values()) < 1e-3


def test_no_squeeze_lifts_the_box_at_friction_inside_the_cone():
    """Squeeze 0 N, seed 0 (real μ 0.454, mass 0.514 kg): the inscribed pyramid's normal force
    lifts the box and holds it after the support drops. The μ pyramid of the earlier cone left
    it on its support (the palms slid 22.5 mm: "not lifted")."""
    metrics, records = run_shake(_config(0.0), stop_after=1.2)
    assert metrics["completed"], metrics["end_reason"]
    assert _risen(records, 1.2) == pytest.approx(0.02, abs=2e-3)
