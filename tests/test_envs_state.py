"""The team's state (``state()``) and the snapshots that restore an episode exactly."""

import numpy as np
import pytest

from coop_envs.carry_v1 import parallel_env
from coop_envs.envs.state import state_size, state_structure


def _actions(env, rng):
    return {a: rng.uniform(-1, 1, 22).astype(np.float32) for a in env.agents}


@pytest.mark.parametrize("n", [2, 4])
def test_state_layout_is_contiguous_and_sized_as_the_space(n):
    structure = state_structure(n, 100, 90)
    stop = 0
    for s in structure.values():
        assert s.start == stop
        stop = s.stop
    assert stop == state_size(n, 100, 90)
    assert structure["hand_references"].stop - structure["hand_references"].start == 12 * n
    assert f"robot_{n - 1}/preview" in structure


def test_state_holds_the_physics_and_the_controller():
    env = parallel_env(max_cycles=50)
    env.reset(seed=2)
    rng = np.random.default_rng(0)
    for _ in range(5):
        env.step(_actions(env, rng))
    state = env.state()
    assert state.shape == env.state_space.shape and state.dtype == np.float32
    core = env.core
    s = state_structure(2, core.nq, core.nv)
    np.testing.assert_array_equal(state[s["qpos"]], core.data.qpos.astype(np.float32))
    assert state[s["time"]][0] == pytest.approx(0.3 + 5 * 0.02)
    positions, _ = core.team.law.hand_references
    np.testing.assert_allclose(state[s["hand_references"]].reshape(4, 6)[:, :3], positions)
    gait = core.team.walkers[1].gait
    np.testing.assert_allclose(state[s["robot_1/preview"]][:6], gait.preview.state.ravel())
    residual = env.batch.action_scale * np.stack([np.ones(22), np.ones(22)])
    assert np.all(np.abs(state[s["previous_residual"]]) <= residual.ravel() + 1e-7)


@pytest.mark.parametrize("mode", ["hold", "interpolate"])
def test_a_restored_snapshot_takes_the_same_next_steps_in_a_fresh_env(mode):
    kwargs = {"max_cycles": 60, "residual_mode": mode, "push_force": 40.0}
    env = parallel_env(**kwargs)
    env.reset(seed=4)
    rng = np.random.default_rng(1)
    for _ in range(12):
        env.step(_actions(env, rng))
    snapshot = env.snapshot()
    state = env.state()
    actions = [_actions(env, rng) for _ in range(6)]
    original = [env.step(a) for a in actions]
    fresh = parallel_env(**kwargs)
    observations = fresh.restore(snapshot)
    np.testing.assert_array_equal(fresh.state(), state)
    assert set(observations) == set(fresh.possible_agents)
    for a, (obs, rewards, terminations, truncations, infos) in zip(actions, original, strict=True):
        obs2, rewards2, terminations2, truncations2, infos2 = fresh.step(a)
        for agent in obs:
            np.testing.assert_array_equal(obs2[agent], obs[agent])
        assert rewards2 == rewards and infos2 == infos
        assert terminations2 == terminations and truncations2 == truncations
    np.testing.assert_array_equal(fresh.state(), env.state())
    # the snapshot stays usable: the original rewinds to it and replays the same steps
    env.restore(snapshot)
    obs, rewards, *_ = env.step(actions[0])
    assert rewards == original[0][1]


def test_a_snapshot_refuses_another_configuration_and_wrong_input():
    env = parallel_env(max_cycles=20)
    env.reset(seed=0)
    snapshot = env.snapshot()
    with pytest.raises(ValueError, match="another EnvConfig"):
        parallel_env(max_cycles=21).restore(snapshot)
    with pytest.raises(TypeError, match="TeamSnapshot"):
        env.restore({"qpos": 0})
    with pytest.raises(RuntimeError, match="reset"):
        parallel_env(max_cycles=20).snapshot()
