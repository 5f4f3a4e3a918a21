"""training.throughput: PPO's rate against the batch's raw rate, with the same teams."""

from tiny_training import TINY

from training import throughput


def test_raw_and_ppo_rates_count_environment_steps():
    # in this process (the CLI uses subprocesses): one copy of a batch of two teams
    raw = throughput.raw_rate({"max_cycles": 4}, 1, 2, steps=2, subprocess=False)
    summary = throughput.ppo_rate(2, 1, 2, timesteps=64, overrides=TINY, subprocess=False)
    assert raw > 0 and summary["env_steps_per_s"] > 0
    assert summary["agent_steps"] == 64 and summary["slots"] == 4  # one TINY rollout: 16 × 4
    assert summary["evaluations"] == [] and summary["evaluation_s"] == 0.0
    assert summary["collect_env_steps_per_s"] >= summary["env_steps_per_s"]
