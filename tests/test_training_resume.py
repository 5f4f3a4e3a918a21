"""A training run killed with SIGKILL resumes from its last checkpoint (``--resume``): step
counter, optimiser state, normaliser statistics, generators and evaluation history carry over;
damaged checkpoints are refused with the file named."""

from __future__ import annotations

import json
import os
import pickle
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import torch
from stable_baselines3 import PPO
from tiny_training import TINY

from training.checkpoints import (
    CheckpointError,
    latest_checkpoint,
    load_checkpoint,
    rng_state,
    set_rng_state,
    state_path,
)
from training.train import TrainConfigError, main, resume_args, train
from training.vec_env import ParallelEnvVecEnv

ROOT = Path(__file__).resolve().parents[1]


def _start(out: Path, timesteps: int) -> subprocess.Popen:
    command = [sys.executable, "-m", "training.train", "--timesteps", str(timesteps)]
    command += ["--seed", "5", "--out", str(out), "--no-progress-bar"]
    for override in TINY:
        command += ["--set", override]
    return subprocess.Popen(command, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)


@pytest.fixture(scope="module")
def killed(tmp_path_factory):
    """A run of 320 agent steps killed with SIGKILL once its 128-step checkpoint is complete."""
    out = tmp_path_factory.mktemp("killed")
    process = _start(out, 320)
    state = out / "checkpoints" / "ppo_state_128_steps.pkl"
    deadline = time.monotonic() + 600
    while not state.is_file():
        if process.poll() is not None:
            raise AssertionError(f"training ended early: {process.stderr.read().decode()[-2000:]}")
        if time.monotonic() > deadline:
            process.kill()
            raise AssertionError("no checkpoint within 600 s")
        time.sleep(0.05)
    os.kill(process.pid, signal.SIGKILL)
    process.wait()
    assert process.returncode == -signal.SIGKILL
    assert not (out / "model.zip").exists() and not (out / "summary.json").exists()
    return out


def test_killed_run_resumes_from_its_last_checkpoint(killed, tmp_path):
    last = latest_checkpoint(killed / "checkpoints", normalized=True)
    at = int(last.name.split("_")[1])
    assert at >= 128
    saved_model = PPO.load(last, device="cpu")
    with state_path(last).open("rb") as f:
        saved = pickle.load(f)
    with (killed / "checkpoints" / f"ppo_vecnormalize_{at}_steps.pkl").open("rb") as f:
        saved_count = pickle.load(f).obs_rms.count
    assert main(["--resume", str(killed), "--no-progress-bar"]) == 0
    summary = json.loads((killed / "summary.json").read_text())
    assert summary["resumed_from"] == at and summary["agent_steps"] == 320
    # the evaluation history goes on from the checkpoint's, without a second step-0 row
    steps = [e["timesteps"] for e in summary["evaluations"]]
    assert steps[0] == 0 and steps == sorted(set(steps)) and steps[-1] == 320
    assert steps[: len(saved["callbacks"]["evaluation"]["history"])] == [
        e["timesteps"] for e in saved["callbacks"]["evaluation"]["history"]
    ]
    final = PPO.load(killed / "model.zip", device="cpu")
    assert final.num_timesteps == 320
    # Adam's step counts went on from the checkpoint's
    step_of = lambda m: next(iter(m.policy.optimizer.state_dict()["state"].values()))["step"]  # noqa: E731
    assert float(step_of(final)) > float(step_of(saved_model)) > 0
    with (killed / "model.vecnormalize.pkl").open("rb") as f:
        assert pickle.load(f).obs_rms.count > saved_count


def test_checkpoint_restores_optimiser_normaliser_and_generators(killed):
    last = latest_checkpoint(killed / "checkpoints", normalized=True)
    venv = ParallelEnvVecEnv(
        [lambda: __import__("coop_envs.carry_v1").carry_v1.parallel_env(max_cycles=10)],
        subprocess=False,
    )
    model, state = load_checkpoint(last, venv, device="cpu")
    saved = PPO.load(last, device="cpu")
    for a, b in zip(
        model.policy.optimizer.state_dict()["state"].values(),
        saved.policy.optimizer.state_dict()["state"].values(),
        strict=True,
    ):
        torch.testing.assert_close(a["exp_avg"], b["exp_avg"], rtol=0, atol=0)
    normalizer = model.get_vec_normalize_env()
    assert normalizer is not None and normalizer.obs_rms.count > 1
    set_rng_state(state["rng"])
    first = (torch.rand(3), np.random.rand(3))  # noqa: NPY002 (the generator SB3 draws from)
    set_rng_state(state["rng"])
    torch.testing.assert_close(torch.rand(3), first[0], rtol=0, atol=0)
    np.testing.assert_array_equal(np.random.rand(3), first[1])  # noqa: NPY002
    assert set(rng_state()) >= {"torch", "numpy", "python"}
    venv.close()


def test_damaged_checkpoints_are_refused_with_the_file_named(tmp_path):
    out = tmp_path / "run"
    train(fresh_args(out, 64))
    checkpoint = out / "checkpoints" / "ppo_64_steps.zip"
    data = checkpoint.read_bytes()
    checkpoint.write_bytes(data[: len(data) // 2])  # truncated
    with pytest.raises(CheckpointError) as error:
        train(resume_args(out, 128, progress_bar=False))
    assert str(error.value).startswith(f"checkpoint file {checkpoint} is damaged or truncated")
    checkpoint.write_bytes(data)
    state = state_path(checkpoint)
    state.write_bytes(b"not a pickle")
    with pytest.raises(CheckpointError, match=rf"checkpoint file {state} is damaged or truncated"):
        train(resume_args(out, 128, progress_bar=False))
    state.unlink()  # an incomplete checkpoint is not offered at all
    with pytest.raises(TrainConfigError, match="no complete checkpoint in"):
        train(resume_args(out, 128, progress_bar=False))
    with pytest.raises(SystemExit):
        main(["--resume", str(tmp_path / "nothing")])


def fresh_args(out: Path, timesteps: int):
    """A tiny in-process run of its own (not a resumption)."""
    from training.train import TrainArgs

    return TrainArgs(
        timesteps=timesteps,
        seed=2,
        out=str(out),
        overrides=(*TINY, "eval_episodes=0"),
        n_envs=1,
        subprocess=False,
        progress_bar=False,
    )
