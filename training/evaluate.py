"""A trained residual policy against the zero residual (the analytic controller) on the same
seeds: ``python -m training.evaluate``.

::

    python -m training.evaluate --model runs/NAME/model.zip --episodes 10 --seed S --json PATH
        [--plot DIR] [--video PATH] [--table PATH] [--max-cycles N]
        [--set env_kwargs.KEY=VALUE ...]
    python -m training.evaluate --model runs/NAME ...

``--set env_kwargs.KEY=VALUE`` evaluates both policies under other conditions than the run
trained on, e.g. ``--set env_kwargs.sensor_faults=datasheet`` (the value is read as YAML);
the JSON then records the environment's keyword arguments. The version, the number of robots
and the robot cannot change: they fix the policy's spaces.

``--model`` is a run directory of either backend of :mod:`training.train` (its final model:
SB3's ``model.zip``, RLlib's ``model/``), an SB3 ``.zip`` (a checkpoint or ``best_model.zip``)
or an RLlib checkpoint directory (``best_model/``, ``checkpoints/rllib_N_steps``); the RLlib
ones need ray installed (not running).

``--plot`` writes the internal wrench, ZMP and object path of the first seed, the summary as
bars and, when the run's ``evaluations.json`` lies beside the model, the learning curve
(``learning.png``).

Episode ``k`` of both policies uses seed ``S + k`` of the environment (``config.yaml`` beside
the model gives its keyword arguments), so both see the same object mass and push. With a zero
action ``carry_v1`` is the analytic symmetry-type controller bit for bit, hence the zero-residual
column is the ``baselines.evaluate`` baseline for ``duration = max_cycles · decision_period``.

The metrics are :func:`coop_envs.envs.episode.episode_metrics`, the function
:func:`baselines.evaluate.run_carry` uses too: computed from every control period (not only
every decision step), with the same keys; the summary and the markdown table are
:mod:`baselines.evaluate`'s.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import yaml

from baselines.carry_plots import (
    plot_internal_wrench,
    plot_object_path,
    plot_zmp_x,
    save_figure,
)
from baselines.evaluate import markdown_table, summary_row, to_json
from baselines.video import write_video
from coop_envs.envs.episode import EpisodeLog, episode_metrics
from coop_envs.envs.parallel_env import CarryParallelEnv
from training.action_map import expand_actions, resolve_components, resolve_prior
from training.paths import normalizer_path
from training.rllib_backend import RllibPolicy

__all__ = [
    "POLICIES",
    "compare_policies",
    "load_policy",
    "load_run",
    "main",
    "plot_learning_curve",
    "run_episode",
    "with_env_overrides",
    "write_comparison",
]

POLICIES = ("residual", "zero_residual")


def run_episode(
    env_kwargs: dict,
    seed: int,
    policy: Callable[[np.ndarray], np.ndarray] | None = None,
    spike_threshold: float = 50.0,
    record: bool = False,
    video: str | None = None,
) -> dict:
    """One episode of ``CarryParallelEnv(**env_kwargs)`` (``carry_v1``, or ``carry_v2`` with
    ``version=2`` among them) reset with ``seed``; returns the metrics of
    :func:`~coop_envs.envs.episode.episode_metrics` (with ``record``, its time series) and the
    episode's ``termination_reason``, ``decision_steps``, ``return_mean`` (over agents).

    Args:
        policy: maps the (n_agents, obs) observations to (n_agents, 22) actions in [−1, 1];
            None is the zero residual (the analytic controller).
    """
    if not spike_threshold > 0:
        raise ValueError(f"spike_threshold must be a positive force [N], got {spike_threshold}")
    kwargs = dict(env_kwargs)
    if video:
        kwargs["render_mode"] = "rgb_array"
    env = CarryParallelEnv(**kwargs)
    log = EpisodeLog(env.core)
    observations, _ = env.reset(seed=seed)
    core = env.core
    agents = list(env.possible_agents)
    n = len(agents)
    frames = [env.render()] if video else []
    episode_return = np.zeros(n)
    reason, cycles = None, 0
    wall0 = time.perf_counter()
    while env.agents:
        obs = np.stack([observations[a] for a in agents])  # (n, obs)
        actions = np.zeros((n, env.action_scale.size)) if policy is None else policy(obs)
        observations, rewards, _, _, infos = env.step(
            {a: np.asarray(actions[i], dtype=np.float64) for i, a in enumerate(agents)}
        )
        episode_return += [rewards[a] for a in agents]
        reason = infos[agents[0]]["termination_reason"]
        cycles += 1
        if video:
            frames.append(env.render())
    wall = time.perf_counter() - wall0
    env.close()
    cfg = env.config
    metrics = episode_metrics(core, log, spike_threshold, record)
    result = {
        "robots": n,
        "controller": cfg.controller,
        "speed_mps": cfg.speed,
        "duration_s": cfg.episode_duration,
        "seed": seed,
        "object_mass_kg": core.nominal_mass * core.perturbation.mass_factor,
        "object_mass_assumed_kg": core.nominal_mass,
        "push": {
            "force_N": cfg.push_force,
            "time_s": core.perturbation.push_time,
            "direction_rad": core.perturbation.push_angle,
        },
        "termination_reason": reason,
        "decision_steps": cycles,
        "wall_s": wall,
        "real_time_factor": metrics["sim_s"] / wall if wall > 0 else None,
        "return_mean": float(episode_return.mean()),
        **metrics,
    }
    if video:
        write_video(video, frames, 1.0 / cfg.decision_period)
    return result


def load_run(model_path: str | Path):
    """The saved PPO model, the resolved configuration (``config.yaml`` beside it, or beside
    ``checkpoints/`` for a checkpoint) and the
    observation normaliser the model was trained with (its ``VecNormalize`` statistics, see
    :func:`training.paths.normalizer_path`; None when it was trained without one)."""
    import pickle

    from stable_baselines3 import PPO

    model_path = Path(model_path)
    if not model_path.is_file():
        raise FileNotFoundError(f"no model at {model_path}; pass the model.zip that training wrote")
    config = _run_config(model_path)
    normalizer = None
    stats = normalizer_path(model_path)
    if stats.is_file():
        # VecNormalize.load is pickle.load + set_venv; only normalize_obs is used here, which
        # needs no environment.
        with stats.open("rb") as f:
            normalizer = pickle.load(f)
    elif (config.get("normalize") or {}).get("obs"):
        raise FileNotFoundError(
            f"{model_path} was trained with observation normalisation but {stats} is missing; "
            "copy it along with the model"
        )
    return PPO.load(model_path, device="cpu"), config, normalizer


def _run_config(model_path: Path) -> dict:
    """``config.yaml`` beside a saved model, or beside ``checkpoints/`` for a checkpoint."""
    config_path = model_path.parent / "config.yaml"
    if not config_path.is_file() and model_path.parent.name == "checkpoints":
        config_path = model_path.parent.parent / "config.yaml"
    if not config_path.is_file():
        raise FileNotFoundError(
            f"no config.yaml beside {model_path}; evaluate needs the resolved training "
            "configuration that python -m training.train writes next to the model"
        )
    return yaml.safe_load(config_path.read_text())


def load_policy(path: str | Path) -> tuple[Callable[[np.ndarray], np.ndarray], dict]:
    """The deterministic policy ((n_agents, obs) → (n_agents, 22)) saved at ``path`` and its
    run's resolved configuration; ``path`` as ``--model`` takes it (module docstring)."""
    path = Path(path)
    if path.is_dir():
        if (path / "model.zip").is_file():
            path = path / "model.zip"
        elif (path / "model").is_dir():
            path = path / "model"
    if path.is_file():
        model, config, normalizer = load_run(path)
        components = resolve_components(config.get("action_components"))
        n_agents = int((config.get("env_kwargs") or {}).get("n_robots", 2))
        prior = resolve_prior(config.get("action_prior"), n_agents)
        return policy_function(model, normalizer, components, prior), config
    if not path.is_dir():
        raise FileNotFoundError(
            f"no model at {path}; pass a run directory of python -m training.train, its "
            "model.zip, or an RLlib checkpoint directory"
        )
    if not (path / "coop_manifest.json").is_file():
        raise FileNotFoundError(
            f"{path} holds neither model.zip (SB3) nor model/ (RLlib) nor an RLlib checkpoint "
            "(coop_manifest.json) of python -m training.train"
        )
    config = _run_config(path)
    agents = [f"humanoid_{i}" for i in range(int(config["env_kwargs"]["n_robots"]))]
    try:
        return RllibPolicy.from_checkpoint(path, agents), config
    except ModuleNotFoundError as error:
        if error.name not in ("ray", "torch") and not (error.name or "").startswith("ray."):
            raise
        raise FileNotFoundError(
            f"{path} is an RLlib checkpoint, which needs ray: pip install 'coop-envs[rllib]'"
        ) from error


def policy_function(
    model,
    normalizer=None,
    components: tuple[int, ...] | None = None,
    prior: np.ndarray | None = None,
) -> Callable[[np.ndarray], np.ndarray]:
    """A deterministic (n_agents, obs) → (n_agents, 22) function of an SB3 model;
    ``normalizer`` (a ``VecNormalize``) normalises the observations as in training;
    ``components``: the action components the model outputs (the run's
    ``action_components``), the others zero; None: all 22; ``prior``: the (n_agents, 22)
    residual added to the model's (the run's ``action_prior``), :mod:`training.action_map`."""

    def act(obs: np.ndarray) -> np.ndarray:
        if normalizer is not None:
            obs = normalizer.normalize_obs(obs)
        actions, _ = model.predict(obs, deterministic=True)
        return expand_actions(np.clip(actions, -1.0, 1.0), components, prior)

    return act


def compare_policies(
    model,
    env_kwargs: dict,
    seeds,
    spike_threshold: float = 50.0,
    record_first: bool = False,
    normalizer=None,
) -> dict:
    """The policy and the zero residual on the same seeds: per-run results and a summary.

    ``model`` is an SB3 model that outputs all 22 components (with its ``normalizer``) or a
    policy function, e.g. :func:`load_policy`'s, which applies a run's ``action_components``
    and ``action_prior``."""
    seeds = list(seeds)
    act = policy_function(model, normalizer) if hasattr(model, "predict") else model
    runs = {name: [] for name in POLICIES}
    for k, seed in enumerate(seeds):
        record = record_first and k == 0
        runs["residual"].append(run_episode(env_kwargs, seed, act, spike_threshold, record))
        runs["zero_residual"].append(run_episode(env_kwargs, seed, None, spike_threshold, record))
    first = runs["zero_residual"][0]
    return {
        "robots": first["robots"],
        "seeds": seeds,
        "speed_mps": first["speed_mps"],
        "duration_s": first["duration_s"],
        "summary": {name: summary_row(r) for name, r in runs.items()},
        "runs": runs,
    }


def without_series(comparison: dict) -> dict:
    runs = {
        name: [{k: v for k, v in r.items() if k != "series"} for r in results]
        for name, results in comparison["runs"].items()
    }
    return {**comparison, "runs": runs}


def plot(comparison: dict, directory: str | Path) -> list[Path]:
    """Internal wrench, ZMP and object path of the first seed, and the summary as bars."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    first = {name: results[0] for name, results in comparison["runs"].items()}
    paths = [
        plot_internal_wrench(first, directory / "internal_wrench.png"),
        plot_zmp_x(first, directory / "zmp_x.png"),
        plot_object_path(first, directory / "object_path.png"),
    ]
    keys = (
        ("internal_force_peak_N_mean", "F^I peak [N]"),
        ("spikes_mean", "spikes"),
        ("zmp_margin_min_m", "min ZMP margin [m]"),
        ("object_position_error_max_m", "max object error [m]"),
    )
    fig, axes = plt.subplots(1, len(keys), figsize=(3 * len(keys), 3))
    names = list(comparison["summary"])
    for ax, (key, title) in zip(axes, keys, strict=True):
        values = [comparison["summary"][name][key] or 0.0 for name in names]
        ax.bar(names, values, color=["C0", "C1"][: len(names)])
        ax.set_title(title, fontsize=9)
        ax.tick_params(axis="x", labelsize=7)
    fig.tight_layout()
    return [*paths, save_figure(fig, directory / "summary.png")]


_CURVE_KEYS = (
    ("return_mean", "return (deterministic)"),
    ("internal_force_peak_N", "F^I peak [N]"),
    ("zmp_margin_min_m", "min ZMP margin [m]"),
    ("object_position_error_max_m", "max object error [m]"),
)


def plot_learning_curve(evaluations: list[dict], path: str | Path) -> Path:
    """The periodic evaluations of a training run (``evaluations.json``: its first row is the
    starting policy, the analytic controller for a zero-initialised residual) against agent
    steps, with the starting value as a dashed line."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    if not evaluations:
        raise ValueError("evaluations is empty: the run made no periodic evaluation")
    steps = [row["timesteps"] / 1000 for row in evaluations]
    fig, axes = plt.subplots(1, len(_CURVE_KEYS), figsize=(3.2 * len(_CURVE_KEYS), 3))
    for ax, (key, title) in zip(axes, _CURVE_KEYS, strict=True):
        values = [np.nan if row.get(key) is None else row[key] for row in evaluations]
        ax.plot(steps, values, "o-", color="C0", markersize=3)
        ax.axhline(values[0], color="C1", linestyle="--", linewidth=1, label="start")
        ax.set_title(title, fontsize=9)
        ax.set_xlabel("agent steps [×1000]", fontsize=8)
        ax.tick_params(labelsize=7)
    axes[0].legend(fontsize=7)
    fig.tight_layout()
    return save_figure(fig, path)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m training.evaluate", description=__doc__.split("\n\n")[0]
    )
    parser.add_argument(
        "--model", required=True, help="run directory, model.zip or RLlib checkpoint directory"
    )
    parser.add_argument("--episodes", type=int, default=10)
    parser.add_argument("--seed", type=int, default=1000, help="first held-out seed")
    parser.add_argument("--json", required=True, metavar="PATH")
    parser.add_argument("--table", metavar="PATH", help="write the markdown table here")
    parser.add_argument("--plot", metavar="DIR", help="write PNG plots here")
    parser.add_argument("--video", metavar="PATH", help="video of the policy's first episode")
    parser.add_argument("--max-cycles", type=int, help="override the episode length")
    parser.add_argument("--spike-threshold", type=float, default=50.0, help="[N]")
    parser.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="env_kwargs.KEY=VALUE",
        help="evaluate with this environment keyword argument changed (YAML value)",
    )
    args = parser.parse_args(argv)
    if args.episodes < 1:
        parser.error(f"--episodes must be ≥ 1, got {args.episodes}")
    try:
        act, config = load_policy(args.model)
    except (FileNotFoundError, ValueError) as error:  # ValueError: a bad config.yaml entry
        parser.error(str(error))
    env_kwargs = dict(config["env_kwargs"])
    if args.max_cycles is not None:
        env_kwargs["max_cycles"] = args.max_cycles
    try:
        env_kwargs = with_env_overrides(env_kwargs, args.set)
    except ValueError as error:
        parser.error(str(error))
    seeds = range(args.seed, args.seed + args.episodes)
    comparison = compare_policies(
        act, env_kwargs, seeds, args.spike_threshold, record_first=bool(args.plot)
    )
    if args.plot:
        plot(comparison, args.plot)
        model = Path(args.model)
        history = (model if model.is_dir() and model.name != "model" else model.parent) / (
            "evaluations.json"
        )
        evaluations = json.loads(history.read_text()) if history.is_file() else []
        if evaluations:
            plot_learning_curve(evaluations, Path(args.plot) / "learning.png")
    if args.video:
        run_episode(env_kwargs, seeds[0], act, args.spike_threshold, video=args.video)
    if args.set:
        comparison = {**comparison, "env_kwargs": env_kwargs}
    write_comparison(comparison, args.json, args.table)
    return 0


_FIXED_BY_THE_POLICY = ("version", "n_robots", "robot")


def with_env_overrides(env_kwargs: dict, overrides) -> dict:
    """``env_kwargs`` with each ``env_kwargs.KEY=VALUE`` of ``overrides`` applied (VALUE read as
    YAML), as a new dict. The keys that fix a policy's spaces (``version``, ``n_robots``,
    ``robot``) may not change; an invalid value fails here, with the environment's message."""
    out = dict(env_kwargs)
    for override in overrides:
        key, sep, text = override.partition("=")
        section, dot, name = key.partition(".")
        if not sep or section != "env_kwargs" or not dot or not name or "." in name:
            raise ValueError(
                f"--set {override!r} must read env_kwargs.KEY=VALUE, e.g. "
                "env_kwargs.sensor_faults=datasheet"
            )
        value = yaml.safe_load(text)
        if name in _FIXED_BY_THE_POLICY and value != env_kwargs.get(name):
            raise ValueError(
                f"--set {override!r}: the policy was trained with {name}="
                f"{env_kwargs.get(name)!r}, which fixes its spaces; it cannot change"
            )
        out[name] = value
    try:
        CarryParallelEnv(**out)
    except ValueError as error:
        raise ValueError(
            f"--set: the environment rejects these keyword arguments: {error}"
        ) from error
    return out


def write_comparison(comparison: dict, json_path: str | Path, table_path=None) -> str:
    """Write ``comparison`` (without its time series) as JSON to ``json_path`` and, when
    ``table_path`` is given, its markdown table there; print the table and return it."""
    Path(json_path).write_text(json.dumps(without_series(comparison), indent=2, default=to_json))
    table = markdown_table(comparison)
    print(table)
    if table_path:
        Path(table_path).write_text(table)
    return table


if __name__ == "__main__":
    sys.exit(main())
