"""The RLlib backend on a Ray cluster it did not start (``--ray-address``): a Ray head started
apart (``ray start --head --block``, on a free port of 127.0.0.1), then a few PPO iterations as
a separate ``python -m training.train`` process that joins it, and a resumption that joins it
again. ``summary.json`` names the Ray instance a run used (``ray.gcs_address``): it must be
the head's, and the run must not have started an instance of its own.

A module of its own: tests/test_training_rllib.py holds a Ray instance inside the test process
for its whole module (its ``local_ray`` fixture); this module starts none in the test process.
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pytest
import yaml
from tiny_training import TINY_RLLIB

pytest.importorskip("ray")
pytest.importorskip("ray.rllib")

ROOT = Path(__file__).resolve().parents[1]
RAY = Path(sys.executable).parent / "ray"  # the CLI of the ray that this python imports
START_S = 180  # the head's start, on a loaded 2-core machine
RUN_S = 600  # one training process (Ray's connection, RLlib's start, two iterations)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _env() -> dict:
    env = dict(os.environ)
    env.setdefault("MUJOCO_GL", "egl")
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(ROOT), env.get("PYTHONPATH")]))
    env["RAY_USAGE_STATS_ENABLED"] = "0"
    return env


def _stop(process: subprocess.Popen) -> None:
    """End the head: SIGTERM to ``ray start --block`` (it stops the node's processes), then
    SIGKILL to whatever of its process group is left."""
    if process.poll() is None:
        process.send_signal(signal.SIGTERM)
        try:
            process.wait(timeout=60)
        except subprocess.TimeoutExpired:
            pass
    try:
        os.killpg(process.pid, signal.SIGKILL)  # its own session: only the head's processes
    except (ProcessLookupError, PermissionError):
        pass
    process.wait(timeout=30)


@pytest.fixture(scope="module")
def head(tmp_path_factory):
    """The GCS address ``127.0.0.1:PORT`` of a Ray head with 2 CPUs, in its own session."""
    if not RAY.is_file():
        pytest.skip(f"no ray command beside {sys.executable}")
    port = _free_port()
    log_path = tmp_path_factory.mktemp("ray_head") / "ray_start.log"
    # Ray's socket paths live under the temp dir and must stay under 107 characters
    temp_dir = tempfile.mkdtemp(prefix="ray", dir="/tmp")
    command = [
        str(RAY),
        "start",
        "--head",
        "--block",
        f"--port={port}",
        "--node-ip-address=127.0.0.1",
        "--num-cpus=2",
        "--include-dashboard=false",
        f"--ray-client-server-port={_free_port()}",
        f"--dashboard-agent-listen-port={_free_port()}",
        f"--temp-dir={temp_dir}",
        "--disable-usage-stats",
    ]
    address = f"127.0.0.1:{port}"
    with log_path.open("w") as log:
        process = subprocess.Popen(
            command, stdout=log, stderr=subprocess.STDOUT, env=_env(), start_new_session=True
        )
    try:
        deadline = time.monotonic() + START_S
        while True:
            if process.poll() is not None:
                pytest.fail(f"ray start exited with {process.returncode}:\n{log_path.read_text()}")
            status = subprocess.run(
                [str(RAY), "status", f"--address={address}"],
                capture_output=True,
                text=True,
                env=_env(),
                timeout=START_S,
            )
            if status.returncode == 0:
                break
            if time.monotonic() > deadline:
                pytest.fail(
                    f"the Ray head at {address} did not answer within {START_S} s:\n"
                    f"{log_path.read_text()}\n{status.stdout}\n{status.stderr}"
                )
            time.sleep(2)
        yield address
    finally:
        _stop(process)
        shutil.rmtree(temp_dir, ignore_errors=True)


def _train(*argv: str) -> subprocess.CompletedProcess:
    command = [sys.executable, "-m", "training.train", *argv]
    result = subprocess.run(
        command, cwd=ROOT, capture_output=True, text=True, env=_env(), timeout=RUN_S
    )
    assert result.returncode == 0, f"{' '.join(command)}\n{result.stderr[-6000:]}"
    return result


def test_a_run_joins_the_cluster_at_ray_address_and_resumes_on_it(head, tmp_path):
    out = tmp_path / "joined"
    argv = ["--backend", "rllib", "--timesteps", "40", "--seed", "3", "--out", str(out)]
    argv += ["--num-env-runners", "1", "--ray-address", head]
    for override in (*TINY_RLLIB, "eval_episodes=0"):
        argv += ["--set", override]
    _train(*argv)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["agent_steps"] == 40 and summary["num_env_runners"] == 1
    # the head's instance, not a new local one: its GCS is the one at the head's port (which
    # the head holds while it runs; Ray reports it at this machine's address, not 127.0.0.1),
    # with the head's 2 CPUs, and the run did not start it
    cluster = summary["ray"]
    assert cluster["gcs_address"].rsplit(":", 1)[1] == head.rsplit(":", 1)[1]
    assert cluster["address"] == head and cluster["started"] is False
    assert cluster["nodes"] == 1 and cluster["cpus"] == 2.0
    config = yaml.safe_load((out / "config.yaml").read_text())
    assert "ray_address" not in config["args"]  # where the cluster was is not part of the run
    # resumed from its checkpoint at 40, on the same cluster
    _train("--resume", str(out), "--timesteps", "80", "--ray-address", head)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["resumed_from"] == 40 and summary["agent_steps"] == 80
    assert summary["ray"]["gcs_address"] == cluster["gcs_address"]
    assert summary["ray"]["started"] is False
