"""carry_v1: the versioned entry points, PettingZoo's AEC api_test and max_cycles_test."""

import os
import shutil
import subprocess
import sys

import numpy as np
import pytest
from pettingzoo.test import api_test, max_cycles_test, render_test

from coop_envs import carry_v1
from coop_envs.envs.parallel_env import CarryParallelEnv


def test_entry_points():
    par = carry_v1.parallel_env(max_cycles=3)
    assert isinstance(par, CarryParallelEnv)
    assert par.metadata["name"] == "carry_v1"
    aec = carry_v1.env(max_cycles=3)
    raw = carry_v1.raw_env(max_cycles=3)
    assert aec.metadata["name"] == raw.metadata["name"] == "carry_v1"
    assert aec.possible_agents == ["humanoid_0", "humanoid_1"]
    assert carry_v1.parallel_env(n_robots=4).possible_agents[-1] == "humanoid_3"


def test_aec_api():
    api_test(carry_v1.env(decision_period=0.005, max_cycles=10), num_cycles=20)


def test_max_cycles():
    max_cycles_test(carry_v1)


def test_aec_zero_actions_match_parallel():
    aec = carry_v1.env(decision_period=0.005, max_cycles=4)
    aec.reset(seed=4)
    for agent in aec.agent_iter():
        done = aec.terminations[agent] or aec.truncations[agent]
        aec.step(None if done else np.zeros(22, dtype=np.float32))
    par = carry_v1.parallel_env(decision_period=0.005, max_cycles=4)
    par.reset(seed=4)
    for _ in range(4):
        par.step({a: np.zeros(22) for a in par.agents})
    inner = aec.unwrapped
    np.testing.assert_array_equal(inner.core.data.qpos, par.core.data.qpos)


_RENDER = """
import numpy as np
from coop_envs import carry_v1
env = carry_v1.parallel_env(render_mode="rgb_array", render_width=64, render_height=48,
                            decision_period=0.005, max_cycles=2)
env.reset(seed=0)
frame = env.render()
assert frame.shape == (48, 64, 3) and frame.dtype == np.uint8 and frame.std() > 0, frame.shape
env.step({a: np.zeros(22) for a in env.agents})
assert env.render().shape == (48, 64, 3)
renderer = env._renderer._renderer
env.reset(seed=1)  # the scene is compiled once: the renderer (and a "human" viewer) stays
assert env.render().shape == (48, 64, 3) and env._renderer._renderer is renderer
env.close()
"""


def _gl_available(backend: str) -> bool:
    code = (
        "import mujoco; r = mujoco.Renderer(mujoco.MjModel.from_xml_string('<mujoco/>'), 8, 8); "
        "r.render(); r.close()"
    )
    env = {**os.environ, "MUJOCO_GL": backend}
    done = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, timeout=60)
    return done.returncode == 0


def test_rgb_array_render():
    backend = next((b for b in ("egl", "osmesa") if _gl_available(b)), None)
    if backend is None:
        pytest.skip("no offscreen OpenGL backend (MUJOCO_GL=egl needs libegl1, osmesa libosmesa6)")
    env = {**os.environ, "MUJOCO_GL": backend}
    done = subprocess.run(
        [sys.executable, "-c", _RENDER], env=env, capture_output=True, text=True, timeout=120
    )
    assert done.returncode == 0, done.stderr


@pytest.mark.skipif(
    not os.environ.get("DISPLAY") or shutil.which("glxinfo") is None,
    reason="render_test opens the human viewer: needs a display",
)
def test_pettingzoo_render_test():
    render_test(lambda render_mode=None: carry_v1.env(render_mode=render_mode, max_cycles=2))
