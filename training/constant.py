"""A constant residual against the zero residual (the analytic controller) on the same seeds:
``python -m training.constant``.

::

    python -m training.constant --action AGENT:COMPONENT=VALUE [--action ...] [--robots 2]
        [--env carry_v1|carry_v2]
        [--episodes 10] [--seed 1000] [--config training/hyperparams/ppo.yaml]
        [--set SECTION.KEY=VALUE ...] --json PATH [--table PATH]

Every decision, agent ``AGENT`` (its index, or ``*`` for every agent) sends ``VALUE`` (a unit
action in [−1, 1], as a policy sends it) on action component ``COMPONENT`` (its index 0–21 or
its name, e.g. ``internal_force.x``: :func:`coop_envs.sensitivity.component_names`); the other
components are zero. The components are in each agent's ego frame, so on the label between two
robots that face each other the same push needs opposite signs, e.g. ``--action
0:internal_force.x=-0.5 --action 1:internal_force.x=0.5``.

The environment's keyword arguments are the hyperparameter file's ``env_kwargs`` for
``--env`` (default ``carry_v1``; ``--set env_kwargs.KEY=VALUE`` overrides them, as in
:mod:`training.train`), so a constant is measured on the interface a policy is trained on. The
table and the JSON are :func:`training.evaluate.compare_policies`' (the column ``residual`` is
the constant).

Why it exists: a constant residual is a retuned analytic controller, not a learned one. It is
the reference that says how much of a learned residual's gain a state-independent offset
already gives, and so how much is left for timing and state
(docs/experiments/carry-v1-round-2.md, "A constant residual").
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable

import numpy as np

from coop_envs.envs.config import ACTION_SIZE
from training.action_map import resolve_prior
from training.evaluate import compare_policies, write_comparison
from training.train import DEFAULT_CONFIG, ENV_IDS, TrainConfigError, load_config

__all__ = ["constant_policy", "main"]


def constant_policy(actions: np.ndarray) -> Callable[[np.ndarray], np.ndarray]:
    """A policy function (as :func:`training.evaluate.run_episode` takes) that returns the
    (n_agents, 22) ``actions`` whatever it observes."""
    actions = np.array(actions, dtype=np.float64)
    if actions.ndim != 2 or actions.shape[1] != ACTION_SIZE:
        raise ValueError(f"actions must be (n_agents, {ACTION_SIZE}), got {actions.shape}")
    if not np.all(np.abs(actions) <= 1.0):
        raise ValueError("actions are unit actions and must lie in [-1, 1]")

    def act(obs: np.ndarray) -> np.ndarray:
        if obs.shape[0] != actions.shape[0]:
            raise ValueError(
                f"the constant has {actions.shape[0]} agents, the environment {obs.shape[0]}"
            )
        return actions.copy()

    return act


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m training.constant", description=__doc__.split("\n\n")[0]
    )
    parser.add_argument("--action", action="append", required=True, metavar="AGENT:COMPONENT=VALUE")
    parser.add_argument("--robots", type=int, default=2, choices=(2, 4))
    parser.add_argument("--env", default="carry_v1", choices=ENV_IDS)
    parser.add_argument("--episodes", type=int, default=10)
    parser.add_argument("--seed", type=int, default=1000, help="first held-out seed")
    parser.add_argument("--config", default=str(DEFAULT_CONFIG), help="hyperparameter YAML")
    parser.add_argument("--set", action="append", default=[], metavar="SECTION.KEY=VALUE")
    parser.add_argument("--spike-threshold", type=float, default=50.0, help="[N]")
    parser.add_argument("--json", required=True, metavar="PATH")
    parser.add_argument("--table", metavar="PATH", help="write the markdown table here")
    args = parser.parse_args(argv)
    if args.episodes < 1:
        parser.error(f"--episodes must be ≥ 1, got {args.episodes}")
    try:
        entry = load_config(args.config, args.env, args.set)
    except TrainConfigError as error:
        parser.error(str(error))
    env_kwargs = {**entry["env_kwargs"], "n_robots": args.robots}
    try:
        actions = resolve_prior(args.action, args.robots, "--action")
    except ValueError as error:
        parser.error(str(error))
    seeds = range(args.seed, args.seed + args.episodes)
    comparison = compare_policies(constant_policy(actions), env_kwargs, seeds, args.spike_threshold)
    write_comparison(
        {**comparison, "env_kwargs": env_kwargs, "actions": actions}, args.json, args.table
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
