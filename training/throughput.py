"""Does PPO keep up with the environment? ``python -m training.throughput``.

::

    python -m training.throughput [--robots 2] [--n-envs 2] [--num-envs 8] [--raw-steps 20]
        [--timesteps N] [--set SECTION.KEY=VALUE ...] [--json PATH]

Measures, with the same processes and teams (``--n-envs`` processes, ``--num-envs`` teams each,
:func:`training.vec_env.carry_vec_env`):

1. the raw rate: environment steps per second of zero actions stepped through the SB3 VecEnv
   (``--raw-steps`` steps of every team; resets included, as in training);
2. PPO's rate: ``python -m training.train`` for ``--timesteps`` agent steps with the YAML file's
   hyperparameters (``--set`` overrides them as in ``training.train``; evaluations and
   checkpoints off), its ``env_steps_per_s`` (collection and
   updates) and ``collect_env_steps_per_s`` (collection alone);

and prints PPO's rate as a fraction of the raw one. The default budget is two PPO rollouts.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from training.train import DEFAULT_CONFIG, TrainArgs, load_config, train
from training.vec_env import carry_vec_env

__all__ = ["main", "ppo_rate", "raw_rate"]


def raw_rate(
    env_kwargs: dict,
    n_envs: int,
    num_envs: int,
    steps: int,
    seed: int = 0,
    subprocess: bool = True,
) -> float:
    """Environment steps per second of ``steps`` zero-action steps of every team."""
    venv = carry_vec_env(env_kwargs, n_envs, num_envs, subprocess=subprocess)
    try:
        venv.seed(seed)
        venv.reset()
        zero = np.zeros((venv.num_envs, *venv.action_space.shape), dtype=np.float32)
        venv.step(zero)  # the first step of each worker pays for imports and caches
        t0 = time.perf_counter()
        for _ in range(steps):
            venv.step(zero)
        wall = time.perf_counter() - t0
    finally:
        venv.close()
    return steps * n_envs * num_envs / wall


def ppo_rate(
    robots: int,
    n_envs: int,
    num_envs: int,
    timesteps: int,
    seed: int = 0,
    overrides=(),
    subprocess: bool = True,
) -> dict:
    """PPO's summary (``env_steps_per_s``, ``collect_env_steps_per_s``, ...) of a short run."""
    with tempfile.TemporaryDirectory(prefix="coop-envs-throughput-") as tmp:
        args = TrainArgs(
            robots=robots,
            timesteps=timesteps,
            seed=seed,
            out=str(Path(tmp) / "run"),
            n_envs=n_envs,
            num_envs=num_envs,
            overrides=(
                *overrides,
                "eval_episodes=0",
                f"checkpoint_every={10 * timesteps}",
            ),
            progress_bar=False,
            subprocess=subprocess,
        )
        return train(args)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m training.throughput", description=__doc__.split("\n\n")[0]
    )
    parser.add_argument("--robots", type=int, default=2, choices=(2, 4))
    parser.add_argument("--n-envs", type=int, default=2, help="processes")
    parser.add_argument("--num-envs", type=int, default=8, help="teams per process")
    parser.add_argument("--raw-steps", type=int, default=20, help="raw steps of every team")
    parser.add_argument("--timesteps", type=int, help="PPO agent steps (default: 2 rollouts)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument(
        "--set", action="append", default=[], metavar="SECTION.KEY=VALUE", dest="overrides"
    )
    parser.add_argument("--json", metavar="PATH")
    args = parser.parse_args(argv)
    for name in ("n_envs", "num_envs", "raw_steps"):
        if getattr(args, name) < 1:
            parser.error(f"--{name.replace('_', '-')} must be ≥ 1, got {getattr(args, name)}")
    entry = load_config(DEFAULT_CONFIG, "carry_v1", args.overrides)
    env_kwargs = {**entry["env_kwargs"], "n_robots": args.robots}
    slots = args.n_envs * args.num_envs * args.robots
    timesteps = args.timesteps or 2 * int(entry["ppo"]["n_steps"]) * slots
    raw = raw_rate(env_kwargs, args.n_envs, args.num_envs, args.raw_steps, args.seed)
    summary = ppo_rate(
        args.robots, args.n_envs, args.num_envs, timesteps, args.seed, tuple(args.overrides)
    )
    result = {
        "robots": args.robots,
        "n_envs": args.n_envs,
        "num_envs": args.num_envs,
        "raw_env_steps_per_s": raw,
        "ppo_env_steps_per_s": summary["env_steps_per_s"],
        "ppo_collect_env_steps_per_s": summary["collect_env_steps_per_s"],
        "ppo_fraction_of_raw": summary["env_steps_per_s"] / raw,
        "ppo_agent_steps": summary["agent_steps"],
    }
    print(
        "| robots | processes | teams / process | raw env steps/s | PPO env steps/s "
        "(collect + update) | PPO collection only | PPO / raw |\n|---|---|---|---|---|---|---|\n"
        f"| {args.robots} | {args.n_envs} | {args.num_envs} | {raw:.1f} | "
        f"{result['ppo_env_steps_per_s']:.1f} | {result['ppo_collect_env_steps_per_s']:.1f} | "
        f"{result['ppo_fraction_of_raw']:.2f} |"
    )
    if args.json:
        Path(args.json).write_text(json.dumps(result, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
