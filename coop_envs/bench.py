"""Speed of the carrying environment: ``python -m coop_envs.bench``.

::

    python -m coop_envs.bench [--robots 2 4] [--steps 100] [--decision-period 0.02] [--seed 0]
        [--json PATH]

For each team size it runs ``--steps`` zero-action steps of ``carry_v0`` (the analytic
baseline; an episode that ends is reset, the reset not timed) and prints

* env steps per second and the real-time factor (simulated seconds per wall second);
* the ratio of one env step's cost to the bare MuJoCo substeps it contains, the bare cost
  measured in the same run: as many ``mj_step`` calls from the reset state, servos holding the
  keyframe posture, with nothing else;
* the per-component profile of the time in ``env.step``: physics (``mj_step`` and the sensor
  read-out of each substep), the controller (split into the walking controllers' estimation,
  footstep planner, preview control, IK, inverse dynamics, balance feedback, and the rest: the
  team law), the metrics, the observation and the reward; ``other`` is the adapter's own share.

Targets of the issue on one core: real-time factor ≥ 10 for two humanoids, ratio ≤ 1.5.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import mujoco
import numpy as np

from coop_envs.envs.config import ACTION_SIZE
from coop_envs.envs.parallel_env import CarryParallelEnv

__all__ = ["benchmark", "main"]

_WALKING = ("estimation", "planner", "preview", "ik", "dynamics", "feedback")


def _bare_substeps(env: CarryParallelEnv, count: int, seed: int) -> float:
    """Wall time [s] of ``count`` bare ``mj_step`` from a fresh reset of ``env``."""
    env.reset(seed=seed)
    model, data = env.core.model, env.core.data
    t0 = time.perf_counter()
    for _ in range(count):
        mujoco.mj_step(model, data)
    return time.perf_counter() - t0


def benchmark(n_robots: int, steps: int, decision_period: float = 0.02, seed: int = 0) -> dict:
    """Time ``steps`` zero-action env steps of ``n_robots`` humanoids (module docstring)."""
    if steps < 1:
        raise ValueError(f"steps must be ≥ 1, got {steps}")
    env = CarryParallelEnv(
        n_robots=n_robots, decision_period=decision_period, max_cycles=max(steps, 1)
    )
    env.reset(seed=seed)
    core = env.core
    core.profile.clear()
    zero = np.zeros(ACTION_SIZE, dtype=np.float32)
    wall = 0.0
    episodes = 1
    for _ in range(steps):
        if not env.agents:
            env.reset(seed=seed + episodes)
            episodes += 1
        actions = {a: zero for a in env.agents}
        t0 = time.perf_counter()
        env.step(actions)
        wall += time.perf_counter() - t0
    profile = core.profile
    substeps = profile.substeps
    sim_time = substeps * env.config.timestep
    bare = _bare_substeps(env, substeps, seed)
    totals = dict(profile.totals)
    walking = sum(totals[k] for k in _WALKING)
    components = {
        "physics": totals["physics"],
        **{f"controller.{k}": totals[k] for k in _WALKING},
        "controller.team_and_rest": totals["controller"] - walking,
        "metrics": totals["metrics"],
        "observation": totals["observation"],
        "reward": totals["reward"],
    }
    components["other"] = wall - sum(components.values())
    per_step = wall / steps
    bare_per_step = bare / substeps * (substeps / steps)
    return {
        "robots": n_robots,
        "steps": steps,
        "episodes": episodes,
        "decision_period_s": decision_period,
        "substeps": substeps,
        "control_periods": profile.periods,
        "sim_s": sim_time,
        "wall_s": wall,
        "steps_per_s": steps / wall,
        "real_time_factor": sim_time / wall,
        "bare_substeps_wall_s": bare,
        "bare_real_time_factor": sim_time / bare,
        "step_to_bare_ratio": per_step / bare_per_step,
        "profile_s": components,
        "profile_fraction": {k: v / wall for k, v in components.items()},
    }


def _table(results: list[dict]) -> str:
    lines = [
        "| robots | steps/s | real-time factor | step / bare substeps | bare MuJoCo RTF |",
        "|---|---|---|---|---|",
    ]
    for r in results:
        lines.append(
            f"| {r['robots']} | {r['steps_per_s']:.1f} | {r['real_time_factor']:.2f} | "
            f"{r['step_to_bare_ratio']:.1f} | {r['bare_real_time_factor']:.1f} |"
        )
    names = list(results[0]["profile_fraction"])
    lines += [
        "",
        "| component | " + " | ".join(f"{r['robots']} robots [%]" for r in results) + " |",
        "|---|" + "---|" * len(results),
    ]
    for name in names:
        cells = " | ".join(f"{100 * r['profile_fraction'][name]:.1f}" for r in results)
        lines.append(f"| {name} | {cells} |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m coop_envs.bench", description=__doc__.split("\n\n")[0]
    )
    parser.add_argument("--robots", type=int, nargs="+", choices=(2, 4), default=[2, 4])
    parser.add_argument("--steps", type=int, default=100, help="env steps per team size")
    parser.add_argument("--decision-period", type=float, default=0.02, help="[s]")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--json", metavar="PATH", help="also write the figures as JSON")
    args = parser.parse_args(argv)
    if args.steps < 1:
        parser.error(f"--steps must be ≥ 1, got {args.steps}")
    results = [benchmark(n, args.steps, args.decision_period, args.seed) for n in args.robots]
    print(_table(results))
    print("\ntargets (one core): real-time factor ≥ 10 for two humanoids, step / bare ≤ 1.5")
    if args.json:
        Path(args.json).write_text(json.dumps(results, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
