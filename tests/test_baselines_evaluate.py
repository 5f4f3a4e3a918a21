"""baselines.evaluate: one carrying run through the command line, with its plots and video."""

import json
import os
import subprocess
import sys

import numpy as np
import pytest

from baselines import video
from baselines.evaluate import run_carry, summary_row


def test_run_stops_at_the_first_fall_or_instability():
    # an absurd push ends the run early, reported, never as an exception
    # (measured: the push at 0.423 s topples robot A at 0.505 s, robot B still stands)
    result = run_carry(duration=1.0, seed=0, push_force=2e4)
    assert result["fell"] and not result["unstable"]
    falls = [r["time_of_fall_s"] for r in result["robots_metrics"] if r["fell"]]
    # the run ends at the control period of the first fall, after the push began
    assert result["sim_s"] == pytest.approx(min(falls))
    assert result["push"]["time_s"] < result["sim_s"] < result["push"]["time_s"] + 0.2
    assert result["controller_us_per_step"] > 0


def test_a_summary_without_a_measured_object_error_says_none_not_zero():
    # a 0.2 s run ends before the 0.3 s settle the object-error metric starts from
    short = run_carry(duration=0.2, seed=0)
    assert short["object_position_error_max_m"] is None
    assert summary_row([short])["object_position_error_max_m"] is None
    # a run that measured one gives the summary its value, unchanged by the unmeasured run
    measured = dict(short, object_position_error_max_m=0.0123)
    assert summary_row([short, measured])["object_position_error_max_m"] == 0.0123


def test_bad_arguments_are_explained():
    with pytest.raises(ValueError, match="duration must be a positive number of seconds"):
        run_carry(duration=0.0)
    with pytest.raises(ValueError, match="controller must be one of"):
        run_carry(controller="master_slave")


@pytest.mark.skipif(video.probe_gl("egl") is not None, reason="no EGL offscreen rendering here")
def test_command_line_writes_json_plots_and_video(tmp_path):
    path = tmp_path / "carry.gif"
    done = subprocess.run(
        [
            *(sys.executable, "-m", "baselines.evaluate", "--duration", "0.4", "--seed", "1"),
            *("--json", str(tmp_path / "r.json"), "--plot", str(tmp_path / "plots")),
            *("--video", str(path)),
        ],
        env={**os.environ, "MUJOCO_GL": "egl"},
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr
    assert path.stat().st_size > 1000
    result = json.loads((tmp_path / "r.json").read_text())
    assert result["sim_s"] == pytest.approx(0.4) and not result["fell"]
    assert result["path"]["kind"] == "straight"
    names = sorted(p.name for p in (tmp_path / "plots").iterdir())
    assert names == [
        "internal_wrench_symmetry.png",
        "object_path_symmetry.png",
        "top_view_symmetry.png",
        "zmp_x_symmetry_robot0.png",
        "zmp_x_symmetry_robot1.png",
    ]


def test_the_team_turns_along_an_arc_and_the_json_records_the_path(tmp_path):
    """8 s on an arc of 1 m radius (ψ̇ = 0.1 rad/s from 2 s): the object turns with its
    reference, the robots turn with it (footsteps from the hands' mid-point), nobody falls."""
    result = run_carry(2, "symmetry", 0.1, 8.0, seed=0, path="arc", radius=1.0, record=True)
    assert result["path"] == {
        "kind": "arc",
        "radius_m": 1.0,
        "speed_m_s": 0.1,
        "start_time_s": 2.0,
        "start_ramp_s": 0.0,
    }
    assert not result["fell"], result["robots_metrics"]
    heading = 0.1 * (8.0 - 2.0) / 1.0  # 0.6 rad at the end
    assert result["object_orientation_error_max_rad"] < 0.05
    assert result["object_position_error_max_m"] < 0.03
    soles = result["series"]["soles"]  # (K, n, 2, 3)
    turned = np.angle(np.exp(1j * (soles[-1, :, :, 2] - soles[0, :, :, 2])))  # (n, 2)
    assert np.all(np.abs(turned - heading) < 0.15), turned  # every foot turned with the object
    with pytest.raises(ValueError, match="radius must be a finite number"):
        run_carry(duration=1.0, path="arc", radius=0.1)


def test_the_sensor_fault_preset_reaches_the_controller_and_the_json_records_it(tmp_path):
    """The same seed with the datasheet's faults: the same draw (mass, push), another
    trajectory, no fall in 1 s; the command line takes the preset by name."""
    plain = run_carry(duration=1.0, seed=2)
    faulty = run_carry(duration=1.0, seed=2, sensor_faults="datasheet")
    assert plain["sensor_faults"] is None
    assert faulty["sensor_faults"]["latency_periods"] == 1
    assert faulty["object_mass_kg"] == plain["object_mass_kg"]
    assert faulty["push"] == plain["push"]
    assert not faulty["fell"]
    assert faulty["internal"]["team"]["peak_N"] != plain["internal"]["team"]["peak_N"]
    done = subprocess.run(
        [
            *(sys.executable, "-m", "baselines.evaluate", "--duration", "0.05"),
            *("--sensor-faults", "datasheet", "--json", str(tmp_path / "r.json")),
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr
    result = json.loads((tmp_path / "r.json").read_text())
    assert result["sensor_faults"]["ft_dropout_periods"] == 4
    refused = subprocess.run(
        [sys.executable, "-m", "baselines.evaluate", "--sensor-faults", "noisy", "--json", "x"],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert refused.returncode == 2 and "invalid choice: 'noisy'" in refused.stderr
