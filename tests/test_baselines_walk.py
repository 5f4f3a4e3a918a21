"""Tests of baselines.walk (CLI, JSON, plots, instability, video) and of the sweep table."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np
import pytest

from baselines import video, walk
from baselines.walk_sweep import summarise
from coop_envs.controllers.walking import WalkingOutput
from coop_envs.sim.scene import Scene, SceneConfig


def test_cli_writes_the_json_keys_and_plots(tmp_path):
    out = tmp_path / "run.json"
    code = walk.main(
        [
            "--speed",
            "0.1",
            "--duration",
            "1.2",
            "--seed",
            "3",
            "--json",
            str(out),
            "--plot",
            str(tmp_path / "plots"),
        ]
    )
    assert code == 0
    result = json.loads(out.read_text())
    assert set(walk.JSON_KEYS) <= set(result)
    assert result["fell"] is False and result["unstable"] is False
    assert result["sim_s"] == pytest.approx(1.2)
    assert result["zmp_margin_min_m"] > 0.03  # still standing: the command starts at 1 s
    assert result["controller_us_per_step"] > 0
    assert set(result["controller_us_breakdown"]) >= {"preview", "ik", "planner", "total"}
    for name in ("zmp.png", "com.png", "footprints.png"):
        assert (tmp_path / "plots" / name).stat().st_size > 1000


def test_seed_sets_the_perturbation():
    a = walk.run_walk(0.0, 0.0, 0.05, seed=1, push_force=0.0, settle_time=0.0)
    b = walk.run_walk(0.0, 0.0, 0.05, seed=1, push_force=0.0, settle_time=0.0)
    c = walk.run_walk(0.0, 0.0, 0.05, seed=2, push_force=0.0, settle_time=0.0)
    assert a["push"] == b["push"] and a["push"] != c["push"]
    assert a["zmp_margin_mean_m"] == b["zmp_margin_mean_m"] != c["zmp_margin_mean_m"]


def test_apply_command_writes_the_three_actuator_groups():
    scene = Scene(SceneConfig(n_robots=1, with_object=False))
    data = scene.make_data("stand")
    q, qd, tau = np.arange(28.0), -np.arange(28.0), np.full(28, 2.0)
    walk.apply_command(scene, data, 0, WalkingOutput(q, qd, tau, None))
    index = scene.robots[0]
    np.testing.assert_array_equal(data.ctrl[index.position_actuators], q)
    np.testing.assert_array_equal(data.ctrl[index.velocity_actuators], qd)
    np.testing.assert_array_equal(data.ctrl[index.torque_actuators], tau)


def test_instability_is_reported_not_raised():
    # an absurd push ends the run as a fall or an instability, never as an exception
    result = walk.run_walk(0.0, 0.0, 1.5, seed=0, push_force=5e4, push_duration=0.2)
    assert result["fell"] or result["unstable"]


def test_video_without_a_backend_fails_clearly(tmp_path, monkeypatch):
    monkeypatch.setattr(video, "gl_backend", lambda: "glfw")
    with pytest.raises(video.VideoUnavailableError) as err:
        video.make_renderer(None)
    assert "needs MUJOCO_GL=egl or MUJOCO_GL=osmesa" in str(err.value)
    code = walk.main(["--duration", "0.05", "--json", str(tmp_path / "r.json"), "--video", "v.gif"])
    assert code == 2


@pytest.mark.skipif(video.probe_gl("egl") is not None, reason="no EGL offscreen rendering here")
def test_video_renders_with_egl(tmp_path):
    path = tmp_path / "walk.gif"
    done = subprocess.run(
        [
            *(sys.executable, "-m", "baselines.walk", "--duration", "0.2", "--push-force", "0"),
            *("--json", str(tmp_path / "r.json"), "--video", str(path)),
        ],
        env={**os.environ, "MUJOCO_GL": "egl"},
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    assert path.stat().st_size > 1000


def test_sweep_table_checks_the_targets():
    base = {
        "fell": False,
        "unstable": False,
        "zmp_margin_mean_m": 0.05,
        "zmp_error_rms_m": 0.01,
        "controller_us_per_step": 500.0,
        "real_time_factor": 2.0,
        "n_steps": 30,
        "distance_m": 2.9,
        "commanded_distance_m": 2.9,
    }
    runs = [
        {**base, "case": "stand", "seed": 0, "zmp_margin_min_m": 0.04, "distance_ratio": None},
        {
            **base,
            "case": "0.1 m/s straight",
            "seed": 0,
            "zmp_margin_min_m": 0.01,
            "distance_ratio": 0.95,
        },
        {
            **base,
            "case": "0.2 m/s straight",
            "seed": 0,
            "zmp_margin_min_m": 0.01,
            "distance_ratio": 0.85,
        },
    ]
    table = summarise(runs).splitlines()
    assert len(table) == 5
    assert table[2].endswith("| yes |")
    assert table[3].endswith("| yes |")
    assert table[4].endswith("| NO |")  # 15 % short of the commanded distance
