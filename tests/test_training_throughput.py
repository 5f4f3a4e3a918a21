"""training.throughput and the training's throughput accounting: what is counted and timed,
on a controlled clock and fake environments, then one real run through both paths."""

from types import SimpleNamespace

import numpy as np
import pytest
from tiny_training import TINY

from training import throughput, train
from training.train import DEFAULT_CONFIG, load_config


class _Clock:
    def __init__(self, now: float = 0.0) -> None:
        self.now = now

    def perf_counter(self) -> float:
        return self.now


class _FakeVenv:
    """A VecEnv of ``num_envs`` slots whose every step takes 0.25 s of the clock."""

    def __init__(self, clock: _Clock, num_envs: int) -> None:
        self.clock, self.num_envs = clock, num_envs
        self.action_space = SimpleNamespace(shape=(22,))
        self.calls = []

    def seed(self, seed):
        self.calls.append(("seed", seed))

    def reset(self):
        self.clock.now += 5.0  # not timed
        self.calls.append("reset")

    def step(self, actions):
        assert actions.shape == (self.num_envs, 22) and not np.any(actions)
        self.clock.now += 0.25
        self.calls.append("step")

    def close(self):
        self.calls.append("close")


def test_raw_rate_times_the_steps_after_the_first_of_every_team(monkeypatch):
    # 3 processes × 4 teams: the venv has 12 slots; 10 timed steps of 0.25 s after a first
    # one that is not timed (it pays for the workers' imports), the reset not timed either
    clock = _Clock()
    made = []

    def fake_vec_env(env_kwargs, n_envs, num_envs, subprocess):
        made.append((env_kwargs, n_envs, num_envs, subprocess))
        made.append(_FakeVenv(clock, n_envs * num_envs))
        return made[-1]

    monkeypatch.setattr(throughput, "carry_vec_env", fake_vec_env)
    monkeypatch.setattr(throughput, "time", clock)
    rate = throughput.raw_rate({"max_cycles": 4}, 3, 4, steps=10, seed=5)
    assert rate == 10 * 12 / (10 * 0.25)
    assert made[0] == ({"max_cycles": 4}, 3, 4, True)
    assert made[1].calls == [("seed", 5), "reset", *["step"] * 11, "close"]


class _FakeModel:
    def __init__(self, num_timesteps: int) -> None:
        self.num_timesteps = num_timesteps
        self.logger = SimpleNamespace(values={})
        self.logger.record = self.logger.values.__setitem__


@pytest.mark.parametrize("start", [0, 1000])
def test_ppo_rates_count_environment_steps_and_leave_side_tasks_out(monkeypatch, tmp_path, start):
    """Two agents, two rollouts of 64 agent steps with updates between them, an evaluation of
    0.5 s inside the first rollout; a resumed run (``start`` 1000) counts its own steps only."""
    clock = _Clock(10.0)
    monkeypatch.setattr(train, "time", clock)
    entry = load_config(DEFAULT_CONFIG, "carry_v1")
    meter, evaluation, _ = train._callbacks(tmp_path, entry, entry["env_kwargs"], 2)
    model = _FakeModel(start)
    meter.init_callback(model)
    meter.on_training_start({}, {})
    for collect_s, side_s, update_s in ((2.0, 0.5, 1.0), (1.0, 0.0, 1.0)):
        meter.on_rollout_start()
        model.num_timesteps += 64
        meter.on_step()
        evaluation.elapsed_s += side_s
        clock.now += collect_s
        meter.on_rollout_end()
        if side_s:  # logged at the first rollout's end: 32 env steps in 1.5 s
            assert model.logger.values["throughput/env_steps_per_s"] == 32 / 1.5
        clock.now += update_s
    # 128 agent steps are 64 env steps, in 5 s less the evaluation's 0.5 s
    assert meter.env_steps_per_s == 64 / 4.5
    assert meter.collect_env_steps_per_s == 64 / (1.5 + 1.0)
    assert model.logger.values["throughput/collect_env_steps_per_s"] == 64 / 2.5


def test_raw_and_ppo_rates_of_a_real_batch():
    # in this process (the CLI uses subprocesses): one copy of a batch of two teams; the
    # accounting is the tests' above, this is the wiring to the real VecEnv and PPO
    raw = throughput.raw_rate({"max_cycles": 4}, 1, 2, steps=2, subprocess=False)
    summary = throughput.ppo_rate(2, 1, 2, timesteps=64, overrides=TINY, subprocess=False)
    assert np.isfinite(raw)
    assert summary["agent_steps"] == 64 and summary["slots"] == 4  # one TINY rollout: 16 × 4
    assert summary["env_steps"] == 32
    assert summary["evaluations"] == [] and summary["evaluation_s"] == 0.0
    # collection alone is faster than collection and the update together
    assert summary["collect_env_steps_per_s"] >= summary["env_steps_per_s"]
