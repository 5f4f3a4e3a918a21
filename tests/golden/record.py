"""Record the golden trajectories that ``tests/test_golden.py`` holds the code to.

::

    python -m tests.golden.record            # rewrites tests/golden/trajectories.npz

Run it only when a change of behaviour is intended (and say so in the commit): the file pins
the trajectories of the code at the commit that wrote it, so that restructuring for speed can
be checked against them. What it records (:func:`record`):

* ``core/{n}r/{controller}``: ``CarryCore`` with no residual, ``DURATION_S`` from the reset
  with seed 7 (object mass, push, grasp and joint offsets drawn as usual); every
  ``EVERY``-th control period: its time since the reset [s], the object pose (position,
  w-x-y-z quaternion), the measured internal wrenches F^I, the full ``qpos`` and the ZMP
  margins; plus the episode metrics of :func:`coop_envs.envs.episode.episode_metrics` over
  the whole run;
* ``env/{n}r``: ``CarryParallelEnv`` (symmetry type) reset with seed 3 and stepped with seeded
  uniform random actions in [-1, 1] for ``ENV_STEPS`` decisions: every agent's observation and
  reward at each step;
* ``versions``: the numerical libraries that computed them and the CPU they ran on
  (:func:`library_versions`); other releases of MuJoCo, Pinocchio, numpy or scipy compute
  other round-off, and so does another CPU under the same releases (their SIMD and BLAS
  kernels are chosen at run time: a recording from another machine, under the same releases,
  differed by 6e-14 in the first object pose on an AMD EPYC with AVX2), so the bit-for-bit
  comparison runs only under the same ones; the tolerance comparison of
  ``tests/test_golden.py`` runs everywhere.
"""

from __future__ import annotations

import json
import platform
import sys
from pathlib import Path

import mujoco
import numpy as np
import pinocchio
import scipy

from coop_envs.envs.config import ACTION_SIZE, EnvConfig
from coop_envs.envs.core import CarryCore
from coop_envs.envs.episode import EpisodeLog, episode_metrics
from coop_envs.envs.parallel_env import CarryParallelEnv

PATH = Path(__file__).with_name("trajectories.npz")
CONTROLLERS = ("symmetry", "position_only", "leader_follower")
TEAMS = (2, 4)
DURATION_S = 3.0
EVERY = 10
CORE_SEED = 7
ENV_SEED = 3
ENV_STEPS = 60


def record_core(n_robots: int, controller: str) -> dict[str, np.ndarray]:
    core = CarryCore(EnvConfig(n_robots=n_robots, controller=controller), duration=DURATION_S)
    log = EpisodeLog(core)
    core.reset(np.random.default_rng(CORE_SEED))
    obj = None
    rows: dict[str, list] = {"time": [], "object": [], "internal": [], "qpos": [], "margins": []}
    for k in range(round(DURATION_S / core.config.control_period)):
        record = core.control_step()
        obj = core.object_body
        if k % EVERY == EVERY - 1 or record.unstable is not None:
            data = core.data
            rows["time"].append(record.time)
            rows["object"].append(np.concatenate([data.xpos[obj], data.xquat[obj]]))
            rows["internal"].append(record.internal)
            rows["qpos"].append(data.qpos.copy())
            rows["margins"].append(record.margins)
        if record.unstable is not None:
            break
    metrics = episode_metrics(core, log)
    out = {name: np.array(value) for name, value in rows.items()}
    out["metrics"] = np.array(json.dumps(metrics, sort_keys=True))
    return out


def record_env(n_robots: int) -> dict[str, np.ndarray]:
    env = CarryParallelEnv(n_robots=n_robots, max_cycles=ENV_STEPS)
    observations, _ = env.reset(seed=ENV_SEED)
    rng = np.random.default_rng(ENV_SEED)
    obs, rewards = [np.stack([observations[a] for a in env.possible_agents])], []
    for _ in range(ENV_STEPS):
        actions = {a: rng.uniform(-1, 1, ACTION_SIZE).astype(np.float32) for a in env.agents}
        observations, reward, _, _, _ = env.step(actions)
        obs.append(np.stack([observations[a] for a in env.possible_agents]))
        rewards.append([reward[a] for a in env.possible_agents])
        if not env.agents:
            break
    return {"observations": np.stack(obs), "rewards": np.array(rewards)}


def cpu_identity() -> str:
    """The machine, the CPU model (Linux: ``/proc/cpuinfo``) and numpy's SIMD features found
    at run time: what picks the SIMD and BLAS kernels under the same library releases."""
    model = platform.processor()
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as cpuinfo:
            for line in cpuinfo:
                if line.startswith("model name"):
                    model = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    try:
        from numpy._core._multiarray_umath import __cpu_features__ as features
    except ImportError:  # numpy < 2
        from numpy.core._multiarray_umath import __cpu_features__ as features
    simd = ",".join(sorted(name for name, present in features.items() if present))
    return f"{platform.machine()} | {model} | {simd}"


def library_versions() -> dict[str, str]:
    """The versions of the libraries whose arithmetic the trajectories depend on, and the CPU
    (:func:`cpu_identity`)."""
    return {
        "mujoco": mujoco.__version__,
        "numpy": np.__version__,
        "pin": pinocchio.__version__,
        "scipy": scipy.__version__,
        "cpu": cpu_identity(),
    }


def record() -> dict[str, np.ndarray]:
    """Every golden array, keyed ``"core/2r/symmetry/qpos"``, ``"env/4r/rewards"``, …"""
    arrays = {"versions": np.array(json.dumps(library_versions(), sort_keys=True))}
    for n in TEAMS:
        for controller in CONTROLLERS:
            for name, value in record_core(n, controller).items():
                arrays[f"core/{n}r/{controller}/{name}"] = value
        for name, value in record_env(n).items():
            arrays[f"env/{n}r/{name}"] = value
    return arrays


def main() -> int:
    np.savez_compressed(PATH, **record())
    print(f"wrote {PATH} ({PATH.stat().st_size / 1024:.0f} KiB)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
