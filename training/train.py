"""Train a residual policy for ``carry_v1`` or ``carry_v2`` with PPO and parameter sharing:
``python -m training.train``.

::

    python -m training.train --env carry_v1|carry_v2 --robots 2 --timesteps N --seed S
        --out runs/NAME
        [--config training/hyperparams/ppo.yaml] [--n-envs K] [--num-envs B]
        [--device auto|cpu|cuda]
        [--set ppo.n_steps=64 --set env_kwargs.max_cycles=200 ...] [--no-progress-bar]
    python -m training.train --resume runs/NAME [--timesteps N]
    python -m training.train --backend rllib ... [--num-env-runners K] [--ray-address ADDR]
        [--policies shared|per_agent] [--critic local|central]

``--backend sb3`` (the default) is Stable-Baselines3, described here; ``--backend rllib`` is
Ray RLlib's PPO (new API stack) on the same YAML entry, run directory layout and evaluations
(:mod:`training.rllib_backend`).

The humanoids are the slots of one SB3 VecEnv (:func:`~training.vec_env.carry_vec_env`:
``n_envs`` subprocesses, each stepping a batch of ``num_envs`` teams together
(:class:`~coop_envs.envs.batch.CarryBatch`), ``n_robots`` slots per team, one shared policy),
with time-outs kept apart from terminations so that PPO bootstraps on them. Team k (counting
every process's teams) starts from seed ``seed + k``. ``N`` counts agent steps
(SB3's ``num_timesteps``); one environment step is ``n_robots`` of them.

``--out`` receives: ``config.yaml`` (the resolved configuration, written before training starts),
``model.zip``, ``best_model.zip`` (best mean return of the periodic evaluations), each with its
observation/return normalisation statistics beside it (``model.vecnormalize.pkl``,
``best_model.vecnormalize.pkl``: SB3's ``VecNormalize``), ``checkpoints/`` (the same pairs plus
the generators' and callbacks' state, :mod:`training.checkpoints`),
``tb/`` (TensorBoard: SB3's losses and rollout statistics, ``eval/*`` — the internal-force peak
and spikes, the ZMP margin minimum, falls, tracking error, return — and ``throughput/*``),
``evaluations.json`` (the first row is the starting policy) and ``summary.json`` (throughput,
wall time). Throughput (``throughput/env_steps_per_s`` in TensorBoard and the summary) counts
environment steps (``n_robots`` agent steps each) per second of collection and PPO updates; the
time of the periodic evaluations and checkpoints is reported apart (``evaluation_s``,
``checkpoint_s``). ``python -m training.throughput`` compares it with the batch's raw rate.
Hyperparameters come from the YAML file keyed by env id; ``--set`` overrides any entry. The env
id sets the environment's version (``env_kwargs.version``: 1 for ``carry_v1``, 2 for
``carry_v2``, :data:`ENV_VERSIONS`), which the resolved ``config.yaml`` records with the other
keyword arguments, so evaluations and ``--resume`` build the same version.

``--resume runs/NAME`` goes on with a run that was stopped or killed: from its newest complete
checkpoint, with the run's own resolved ``config.yaml`` (not the YAML file as it is now), until
its budget (or a new ``--timesteps``). The step counter, the optimiser's state, the normaliser's
statistics, the random-number generators and the evaluation history carry over; the
environment copies start new episodes.

Two choices make PPO usable on a residual of a stiff grasp (both on by default, both in the
YAML): ``normalize`` (running mean/variance of the observations — hand wrenches of hundreds of
newtons beside joint angles of a fraction of a radian — and of the returns), and
``zero_init_action`` (the policy's action head starts at zero weights and biases, so the
deterministic policy *is* the analytic controller at step 0 and exploration comes only from
``log_std_init``; SB3's default 0.01-gain head starts at a nonzero residual).
"""

from __future__ import annotations

import argparse
import json
import platform
import sys
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
import yaml

from baselines.evaluate import worst_object_error
from coop_envs.envs.config import EnvConfigError
from coop_envs.envs.parallel_env import CarryParallelEnv
from coop_envs.sensitivity import component_names
from training import rllib_backend
from training.action_map import resolve_components, resolve_prior
from training.checkpoints import (
    CheckpointError,
    latest_checkpoint,
    load_checkpoint,
    save_checkpoint,
    set_rng_state,
)
from training.common import TrainConfigError
from training.evaluate import policy_function, run_episode
from training.paths import normalizer_path

__all__ = [
    "BACKENDS",
    "ENV_IDS",
    "ENV_VERSIONS",
    "TrainArgs",
    "TrainConfigError",
    "evaluation_row",
    "load_config",
    "main",
    "resume_args",
    "train",
]

DEFAULT_CONFIG = Path(__file__).parent / "hyperparams" / "ppo.yaml"
ENV_VERSIONS = {"carry_v1": 1, "carry_v2": 2}
"""Each env id's ``EnvConfig.version``."""
ENV_IDS = tuple(ENV_VERSIONS)
_SECTIONS = {
    "action_components",
    "action_prior",
    "n_envs",
    "num_envs",
    "checkpoint_every",
    "eval_every",
    "eval_episodes",
    "eval_seed",
    "env_kwargs",
    "normalize",
    "zero_init_action",
    "ppo",
    "rllib",
}
BACKENDS = ("sb3", "rllib")
_NORMALIZE_KEYS = {"obs", "reward", "clip_obs", "clip_reward"}


@dataclass(frozen=True)
class TrainArgs:
    """One training run."""

    env: str = "carry_v1"
    """Environment id, a key of the hyperparameter file."""
    robots: int = 2
    """Humanoids in the team (``n_robots`` of the environment): 2 or 4."""
    timesteps: int = 100_000
    """Training budget in agent steps (``n_robots`` per environment step)."""
    seed: int = 0
    """Seed of PPO and of the teams (team ``k`` starts from ``seed + k``)."""
    out: str = "runs/carry"
    """Run directory."""
    config: str = str(DEFAULT_CONFIG)
    """Hyperparameter YAML file keyed by env id."""
    overrides: tuple[str, ...] = ()
    """``SECTION.KEY=VALUE`` entries (VALUE parsed as YAML) applied over the file's entry."""
    n_envs: int | None = None
    """Environment processes; None: the file's ``n_envs``."""
    num_envs: int | None = None
    """Teams per process, stepped together as one batch; None: the file's ``num_envs``."""
    device: str = "auto"
    """``"auto"`` (a GPU when torch sees one, else the CPU), ``"cpu"`` or ``"cuda"``."""
    progress_bar: bool = True
    """Show SB3's progress bar (tqdm and rich)."""
    subprocess: bool = True
    """Run the copies in subprocesses (False: in this process, for debugging)."""
    resume: bool = False
    """Go on from the newest checkpoint in ``out`` with the run's ``config.yaml`` (see
    :func:`resume_args`), instead of starting anew."""
    backend: str = "sb3"
    """``"sb3"`` (Stable-Baselines3) or ``"rllib"`` (Ray RLlib, :mod:`training.rllib_backend`)."""
    policies: str | None = None
    """RLlib: ``"shared"`` (one module for every agent) or ``"per_agent"``; None: the file's
    ``rllib.policies``."""
    num_env_runners: int | None = None
    """RLlib: env runners (Ray actors; 0 samples in this process); None: the file's
    ``rllib.num_env_runners``."""
    ray_address: str | None = None
    """RLlib: the address of a running Ray cluster to join; None starts Ray locally."""
    critic: str | None = None
    """RLlib: what the value function reads, ``"local"`` (the agent's observation, independent
    PPO) or ``"central"`` (the env's ``state()``, MAPPO); None: the file's ``rllib.critic``."""

    def __post_init__(self) -> None:
        if self.env not in ENV_IDS:
            raise TrainConfigError(f"env must be one of {list(ENV_IDS)}, got {self.env!r}")
        if self.robots not in (2, 4):
            raise TrainConfigError(f"robots must be 2 or 4, got {self.robots!r}")
        if not (isinstance(self.timesteps, int) and self.timesteps >= 1):
            raise TrainConfigError(f"timesteps must be an integer ≥ 1, got {self.timesteps!r}")
        for name in ("n_envs", "num_envs"):
            value = getattr(self, name)
            if value is not None and not (isinstance(value, int) and value >= 1):
                raise TrainConfigError(f"{name} must be an integer ≥ 1, got {value!r}")
        if self.device not in ("auto", "cpu", "cuda"):
            raise TrainConfigError(f"device must be 'auto', 'cpu' or 'cuda', got {self.device!r}")
        if self.backend not in BACKENDS:
            raise TrainConfigError(f"backend must be one of {list(BACKENDS)}, got {self.backend!r}")
        rllib_only = {
            "policies": self.policies,
            "num_env_runners": self.num_env_runners,
            "ray_address": self.ray_address,
            "critic": self.critic,
        }
        if self.backend == "sb3":
            given = [k for k, v in rllib_only.items() if v is not None]
            if given:
                raise TrainConfigError(
                    f"{given} apply to the rllib backend only; add backend rllib"
                )
        elif self.n_envs is not None:
            raise TrainConfigError(
                "n_envs (SB3's environment processes) does not apply to the rllib backend; "
                "use num_env_runners"
            )


def _apply_override(entry: dict, override: str) -> None:
    key, sep, text = override.partition("=")
    if not sep or not key:
        raise TrainConfigError(
            f"override {override!r} must read SECTION.KEY=VALUE, e.g. ppo.n_steps=64"
        )
    path = key.split(".")
    if path[0] not in _SECTIONS:
        raise TrainConfigError(
            f"override {override!r}: unknown section {path[0]!r}; valid ones are "
            f"{sorted(_SECTIONS)}"
        )
    node = entry
    for name in path[:-1]:
        node = node.setdefault(name, {})
        if not isinstance(node, dict):
            raise TrainConfigError(f"override {override!r}: {name!r} is not a mapping")
    node[path[-1]] = yaml.safe_load(text)


def load_config(path: str | Path, env_id: str, overrides=()) -> dict:
    """The hyperparameter entry of ``env_id`` in the YAML file, with ``overrides`` applied and
    ``env_kwargs.version`` set to the env id's (:data:`ENV_VERSIONS`; a different version in
    the file or the overrides is an error)."""
    if env_id not in ENV_VERSIONS:
        raise TrainConfigError(f"env must be one of {list(ENV_IDS)}, got {env_id!r}")
    path = Path(path)
    if not path.is_file():
        raise TrainConfigError(f"hyperparameter file {path} does not exist")
    document = yaml.safe_load(path.read_text()) or {}
    if env_id not in document:
        raise TrainConfigError(
            f"{path} has no entry for env {env_id!r}; its entries are {sorted(document)}"
        )
    entry = json.loads(json.dumps(document[env_id]))  # a deep copy
    unknown = sorted(set(entry) - _SECTIONS)
    if unknown:
        raise TrainConfigError(
            f"{path}: entry {env_id!r} has unknown keys {unknown}; valid ones are "
            f"{sorted(_SECTIONS)}"
        )
    if "ppo" not in entry:
        raise TrainConfigError(f"{path}: entry {env_id!r} needs a 'ppo' mapping")
    for override in overrides:
        _apply_override(entry, override)
    env_kwargs = entry["env_kwargs"] = entry.get("env_kwargs") or {}
    if not isinstance(env_kwargs, dict):
        raise TrainConfigError(
            f"{path}: entry {env_id!r} has env_kwargs {env_kwargs!r}; it must be a mapping of "
            "EnvConfig's keyword arguments"
        )
    version = ENV_VERSIONS[env_id]
    if env_kwargs.setdefault("version", version) != version:
        raise TrainConfigError(
            f"{path}: entry {env_id!r} sets env_kwargs.version={env_kwargs['version']!r}, but "
            f"{env_id} is version {version}; leave env_kwargs.version out (the env id sets it)"
        )
    entry.setdefault("n_envs", 1)
    entry.setdefault("num_envs", 1)
    entry.setdefault("checkpoint_every", 50_000)
    entry.setdefault("eval_every", 25_000)
    entry.setdefault("eval_episodes", 2)
    entry.setdefault("eval_seed", 100_000)
    entry.setdefault("zero_init_action", True)
    try:
        components = resolve_components(entry.setdefault("action_components", None))
    except ValueError as error:
        raise TrainConfigError(f"{path}: {error}") from None
    if components is not None:  # recorded by name in config.yaml
        names = component_names()
        entry["action_components"] = [names[k] for k in components]
    try:
        resolve_prior(entry.setdefault("action_prior", None), None)  # agents checked in train
    except ValueError as error:
        raise TrainConfigError(f"{path}: {error}") from None
    normalize = entry.setdefault("normalize", {})
    if not isinstance(normalize, dict) or set(normalize) - _NORMALIZE_KEYS:
        raise TrainConfigError(
            f"{path}: normalize must be a mapping with keys among {sorted(_NORMALIZE_KEYS)}, "
            f"got {normalize!r}"
        )
    normalize.setdefault("obs", True)
    normalize.setdefault("reward", True)
    normalize.setdefault("clip_obs", 10.0)
    normalize.setdefault("clip_reward", 10.0)
    return entry


def _device(name: str) -> str:
    import torch

    if name == "auto":
        return "cuda" if torch.cuda.is_available() else "cpu"
    if name == "cuda" and not torch.cuda.is_available():
        raise TrainConfigError("device 'cuda' asked for but torch sees no GPU; use auto or cpu")
    return name


def _ppo_kwargs(ppo: dict) -> dict:
    import torch

    kwargs = json.loads(json.dumps(ppo))
    kwargs.pop("policy", None)
    policy_kwargs = kwargs.get("policy_kwargs") or {}
    activation = policy_kwargs.get("activation_fn")
    if isinstance(activation, str):
        if not hasattr(torch.nn, activation):
            raise TrainConfigError(
                f"ppo.policy_kwargs.activation_fn {activation!r} is not a torch.nn module name "
                "(e.g. Tanh, ReLU)"
            )
        policy_kwargs["activation_fn"] = getattr(torch.nn, activation)
    kwargs["policy_kwargs"] = policy_kwargs
    return kwargs


def _save(model, path: Path) -> None:
    """``model`` to ``path`` (a .zip) and its ``VecNormalize`` statistics, if any, beside it."""
    model.save(path)
    normalizer = model.get_vec_normalize_env()
    if normalizer is not None:
        normalizer.save(str(normalizer_path(path)))


def evaluation_row(env_kwargs: dict, seeds, act, timesteps: int) -> dict:
    """One periodic evaluation: the deterministic policy ``act`` ((n_agents, obs) →
    (n_agents, 22)) on ``seeds``, summarised as a row of ``evaluations.json``."""
    runs = [run_episode(env_kwargs, seed, act) for seed in seeds]
    team = [r["internal"]["team"] for r in runs if "team" in r["internal"]]
    margins = [
        m["zmp_margin_min_m"]
        for r in runs
        for m in r["robots_metrics"]
        if m["zmp_margin_min_m"] is not None
    ]
    return {
        "timesteps": int(timesteps),
        "return_mean": float(np.mean([r["return_mean"] for r in runs])),
        "falls": int(sum(r["fell"] for r in runs)),
        "internal_force_peak_N": float(np.mean([t["peak_N"] for t in team])) if team else None,
        "spikes": float(np.mean([t["spikes"] for t in team])) if team else None,
        "zmp_margin_min_m": min(margins) if margins else None,
        "object_position_error_max_m": worst_object_error(runs),
    }


def _callbacks(out: Path, entry: dict, env_kwargs: dict, n_agents: int):
    from stable_baselines3.common.callbacks import BaseCallback

    components = resolve_components(entry.get("action_components"))  # what the policy outputs
    prior = resolve_prior(entry.get("action_prior"), n_agents)  # what is added to it

    class Throughput(BaseCallback):
        """Environment steps per second of collection and updates together (``env_steps_per_s``)
        and of collection alone (``collect_env_steps_per_s``); the time of the ``side_tasks``
        (callbacks with an ``elapsed_s``: the evaluations and checkpoints) is left out of both."""

        def __init__(self, side_tasks) -> None:
            super().__init__()
            self.side_tasks = side_tasks

        def _side_s(self) -> float:
            return sum(task.elapsed_s for task in self.side_tasks)

        def _on_training_start(self) -> None:
            self.start = time.perf_counter()
            self.start_side = self._side_s()
            self.start_timesteps = self.num_timesteps  # nonzero when resumed
            self.collect_s = 0.0
            self.collected = 0

        def _on_rollout_start(self) -> None:
            self.rollout_start = time.perf_counter()
            self.rollout_side = self._side_s()
            self.rollout_steps = self.num_timesteps

        def _on_rollout_end(self) -> None:
            elapsed = time.perf_counter() - self.rollout_start
            self.collect_s += elapsed - (self._side_s() - self.rollout_side)
            self.collected += self.num_timesteps - self.rollout_steps
            self.logger.record("throughput/env_steps_per_s", self.env_steps_per_s)
            self.logger.record("throughput/collect_env_steps_per_s", self.collect_env_steps_per_s)

        def _on_step(self) -> bool:
            return True

        @property
        def wall_s(self) -> float:
            """Collection and updates since the start [s]."""
            return time.perf_counter() - self.start - (self._side_s() - self.start_side)

        @property
        def env_steps_per_s(self) -> float:
            steps = self.num_timesteps - self.start_timesteps
            return steps / n_agents / max(self.wall_s, 1e-9)

        @property
        def collect_env_steps_per_s(self) -> float:
            return self.collected / n_agents / max(self.collect_s, 1e-9)

    class CarryEval(BaseCallback):
        """At the start and every ``eval_every`` agent steps: the deterministic policy on fixed
        seeds, logged under ``eval/`` with the metrics of ``baselines.evaluate``; keeps the best
        model."""

        def __init__(self) -> None:
            super().__init__()
            self.every = max(int(entry["eval_every"]), 1)
            self.seeds = [entry["eval_seed"] + k for k in range(int(entry["eval_episodes"]))]
            self.next = self.every
            self.history = []
            self.best = -np.inf
            self.elapsed_s = 0.0

        def _on_training_start(self) -> None:
            # step 0: the starting policy (the analytic controller when zero-init); a resumed
            # run has its history
            if self.seeds and not self.history:
                self.evaluate()

        def state(self) -> dict:
            return {"history": list(self.history), "best": self.best, "next": self.next}

        def restore(self, state: dict) -> None:
            self.history = list(state["history"])
            self.best = state["best"]
            self.next = state["next"]

        def _on_step(self) -> bool:
            if self.num_timesteps >= self.next and self.seeds:
                self.next += self.every
                self.evaluate()
            return True

        def evaluate(self) -> None:
            t0 = time.perf_counter()
            act = policy_function(self.model, self.model.get_vec_normalize_env(), components, prior)
            row = evaluation_row(env_kwargs, self.seeds, act, self.num_timesteps)
            for key, value in row.items():
                if key != "timesteps" and value is not None:
                    self.logger.record(f"eval/{key}", value)
            self.history.append(row)
            (out / "evaluations.json").write_text(json.dumps(self.history, indent=2))
            if row["return_mean"] > self.best:
                self.best = row["return_mean"]
                _save(self.model, out / "best_model.zip")
            self.elapsed_s += time.perf_counter() - t0

    class Checkpoint(BaseCallback):
        """Every ``checkpoint_every`` agent steps: :func:`training.checkpoints.save_checkpoint`
        with the evaluation's state."""

        def __init__(self, evaluation: CarryEval) -> None:
            super().__init__()
            self.every = max(int(entry["checkpoint_every"]), 1)
            self.evaluation = evaluation
            self.next = self.every
            self.elapsed_s = 0.0

        def _on_training_start(self) -> None:
            self.next = (self.num_timesteps // self.every + 1) * self.every

        def _on_step(self) -> bool:
            if self.num_timesteps >= self.next:
                t0 = time.perf_counter()
                self.next += self.every
                save_checkpoint(
                    self.model, out / "checkpoints", {"evaluation": self.evaluation.state()}
                )
                self.elapsed_s += time.perf_counter() - t0
            return True

    evaluation = CarryEval()
    checkpoint = Checkpoint(evaluation)
    return Throughput([evaluation, checkpoint]), evaluation, checkpoint


def train(args: TrainArgs) -> dict:
    """Run one training; returns the summary written to ``out/summary.json``."""
    if args.backend == "rllib":
        return _train_rllib(args)
    import stable_baselines3
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecMonitor, VecNormalize

    from training.vec_env import ActionMapVecEnv, carry_vec_env

    out = Path(args.out)
    if args.resume:
        saved = _saved_config(out)
        entry = {k: saved[k] for k in _RESUMED_SECTIONS}
        n_envs = int(saved["n_envs"])
        num_envs = int(saved.get("num_envs", 1))
        env_kwargs = dict(saved["env_kwargs"])
        # absent from runs older than these keys
        entry["action_components"] = saved.get("action_components")
        entry["action_prior"] = saved.get("action_prior")
        normalized = bool(entry["normalize"]["obs"] or entry["normalize"]["reward"])
        checkpoint_path = latest_checkpoint(out / "checkpoints", normalized)
        if checkpoint_path is None:
            raise TrainConfigError(
                f"--resume {out}: no complete checkpoint in {out / 'checkpoints'} (each needs "
                "ppo_N_steps.zip, ppo_state_N_steps.pkl and, when normalising, "
                "ppo_vecnormalize_N_steps.pkl); start the run anew instead"
            )
    else:
        entry = load_config(args.config, args.env, args.overrides)
        n_envs = args.n_envs if args.n_envs is not None else int(entry["n_envs"])
        num_envs = args.num_envs if args.num_envs is not None else int(entry["num_envs"])
        env_kwargs = {**entry["env_kwargs"], "n_robots": args.robots}
    _check_env_kwargs(env_kwargs)  # before any subprocess starts
    try:
        prior = resolve_prior(entry["action_prior"], int(env_kwargs.get("n_robots", 2)))
    except ValueError as error:
        raise TrainConfigError(f"{error} (the agents are the --robots humanoids)") from None
    device = _device(args.device)
    ppo = _ppo_kwargs(entry["ppo"])
    out.mkdir(parents=True, exist_ok=True)
    resolved = _resolved_config(
        args,
        entry,
        env_kwargs,
        n_envs,
        num_envs,
        device,
        {"stable_baselines3": stable_baselines3.__version__, "torch": str(torch.__version__)},
    )
    if not args.resume:
        (out / "config.yaml").write_text(yaml.safe_dump(resolved, sort_keys=False))
    venv = VecMonitor(carry_vec_env(env_kwargs, n_envs, num_envs, subprocess=args.subprocess))
    components = resolve_components(entry["action_components"])
    if components is not None or prior is not None:
        venv = ActionMapVecEnv(venv, components, prior)
    norm = entry["normalize"]
    if args.resume:
        try:
            model, state = load_checkpoint(checkpoint_path, venv, device)
        except CheckpointError:
            venv.close()
            raise
        venv = model.get_env()
        return _learn(model, venv, args, out, entry, env_kwargs, (n_envs, num_envs), device, state)
    if norm["obs"] or norm["reward"]:
        venv = VecNormalize(
            venv,
            norm_obs=bool(norm["obs"]),
            norm_reward=bool(norm["reward"]),
            clip_obs=float(norm["clip_obs"]),
            clip_reward=float(norm["clip_reward"]),
            gamma=float(entry["ppo"].get("gamma", 0.99)),
        )
    try:
        model = PPO(
            entry["ppo"].get("policy", "MlpPolicy"),
            venv,
            seed=args.seed,
            device=device,
            tensorboard_log=str(out / "tb"),
            verbose=0,
            **ppo,
        )
        if entry["zero_init_action"]:
            torch.nn.init.zeros_(model.policy.action_net.weight)
            torch.nn.init.zeros_(model.policy.action_net.bias)
    except BaseException:
        venv.close()
        raise
    return _learn(model, venv, args, out, entry, env_kwargs, (n_envs, num_envs), device, None)


def _learn(model, venv, args: TrainArgs, out: Path, entry, env_kwargs, sizes, device, state):
    """Train ``model`` up to ``args.timesteps`` agent steps (from a checkpoint's ``state`` when
    resuming) and write the outputs; closes ``venv``."""
    from stable_baselines3.common.callbacks import CallbackList

    try:
        throughput, evaluation, checkpoint = _callbacks(out, entry, env_kwargs, args.robots)
        resumed_from = None
        if state is not None:
            resumed_from = int(model.num_timesteps)
            evaluation.restore(state["callbacks"]["evaluation"])
            set_rng_state(state["rng"])  # after SB3 reseeded them while loading the model
        wall0 = time.perf_counter()
        model.learn(
            max(args.timesteps - int(model.num_timesteps), 0),
            callback=CallbackList([throughput, evaluation, checkpoint]),
            progress_bar=args.progress_bar,
            reset_num_timesteps=state is None,
        )
        wall = time.perf_counter() - wall0
        _save(model, out / "model.zip")
    finally:
        venv.close()
    summary = {
        "resumed_from": resumed_from,
        "agent_steps": int(model.num_timesteps),
        "env_steps": int(model.num_timesteps) // args.robots,
        "n_envs": sizes[0],
        "num_envs": sizes[1],
        "slots": sizes[0] * sizes[1] * args.robots,
        "device": device,
        "wall_s": wall,
        "evaluation_s": evaluation.elapsed_s,
        "checkpoint_s": checkpoint.elapsed_s,
        "env_steps_per_s": throughput.env_steps_per_s,
        "collect_env_steps_per_s": throughput.collect_env_steps_per_s,
        "evaluations": evaluation.history,
    }
    (out / "summary.json").write_text(json.dumps(summary, indent=2))
    return summary


def _check_env_kwargs(env_kwargs: dict) -> None:
    """Invalid environment keyword arguments fail here, before any worker or Ray starts.

    It builds the environment: some checks live in the scene, not in ``EnvConfig`` (an object
    too short for the hands, found when the scene is compiled)."""
    try:
        CarryParallelEnv(**env_kwargs)
    except EnvConfigError as error:
        raise TrainConfigError(f"env_kwargs: {error}") from error


def _resolved_config(
    args, entry, env_kwargs, n_envs, num_envs, device, library, backend=None, rllib=None
) -> dict:
    """What ``config.yaml`` records of a run, for either backend: ``library`` holds the
    backend's library versions, torch's included (between python's and numpy's); ``backend``
    and the ``rllib`` section
    appear only when given (an SB3 run's file stays as it was)."""
    resolved = {"args": _saved_args(args)}
    if backend is not None:
        resolved["backend"] = backend
    resolved.update(
        {
            "env_id": args.env,
            "n_envs": n_envs,
            "num_envs": num_envs,
            "device": device,
            "env_kwargs": env_kwargs,
            **{
                k: entry[k]
                for k in ("checkpoint_every", "eval_every", "eval_episodes", "eval_seed")
            },
            "normalize": entry["normalize"],
            "zero_init_action": bool(entry["zero_init_action"]),
            "action_components": entry.get("action_components"),
            "action_prior": entry.get("action_prior"),
            "ppo": entry["ppo"],
        }
    )
    if rllib is not None:
        resolved["rllib"] = rllib
    resolved["versions"] = {
        "python": platform.python_version(),
        **library,
        "numpy": np.__version__,
    }
    return resolved


def _saved_args(args: TrainArgs) -> dict:
    saved = {**asdict(args), "overrides": list(args.overrides)}
    saved.pop("ray_address")  # where the cluster was, not part of the run
    return saved


def _train_rllib(args: TrainArgs) -> dict:
    """The RLlib backend: configuration and run directory as for SB3, training by
    :func:`training.rllib_backend.train_rllib`."""
    try:
        import ray
        import torch
    except ImportError as error:
        raise TrainConfigError(
            f"the rllib backend needs {error.name!r}, which is not installed; install the "
            "rllib extra: pip install 'coop-envs[rllib,train]'"
        ) from error

    out = Path(args.out)
    checkpoint = None
    if args.resume:
        saved = _saved_config(out)
        entry = {k: saved[k] for k in _RESUMED_SECTIONS}
        entry["rllib"] = saved.get("rllib")
        num_envs = int(saved.get("num_envs", 1))
        env_kwargs = dict(saved["env_kwargs"])
        checkpoint = rllib_backend.latest_rllib_checkpoint(out / "checkpoints")
        if checkpoint is None:
            raise TrainConfigError(
                f"--resume {out}: no checkpoint in {out / 'checkpoints'} (rllib_N_steps "
                "directories); start the run anew instead"
            )
        section = rllib_backend.rllib_section(entry, None, None)
    else:
        entry = load_config(args.config, args.env, args.overrides)
        if entry["action_components"] is not None:
            raise TrainConfigError(
                "action_components is supported by the sb3 backend only; set it to null (all "
                "22 components) for --backend rllib"
            )
        if entry["action_prior"]:
            raise TrainConfigError(
                "action_prior is supported by the sb3 backend only; set it to null for "
                "--backend rllib"
            )
        num_envs = args.num_envs if args.num_envs is not None else int(entry["num_envs"])
        env_kwargs = {**entry["env_kwargs"], "n_robots": args.robots}
        section = rllib_backend.rllib_section(
            entry, args.policies, args.num_env_runners, args.critic
        )
    _check_env_kwargs(env_kwargs)
    device = _device(args.device)
    resolved = _resolved_config(
        args,
        entry,
        env_kwargs,
        None,
        num_envs,
        device,
        {"ray": ray.__version__, "torch": str(torch.__version__)},
        backend="rllib",
        rllib=section,
    )
    # invalid ppo or rllib entries fail here, before Ray starts
    rllib_backend.ppo_config(entry, env_kwargs, section, args.seed, num_envs, device)
    out.mkdir(parents=True, exist_ok=True)
    if not args.resume:
        (out / "config.yaml").write_text(yaml.safe_dump(resolved, sort_keys=False))
    seeds = [entry["eval_seed"] + k for k in range(int(entry["eval_episodes"]))]

    def evaluate(act, timesteps: int) -> dict:
        return evaluation_row(env_kwargs, seeds, act, timesteps)

    return rllib_backend.train_rllib(args, entry, env_kwargs, out, resolved, checkpoint, evaluate)


_RESUMED_SECTIONS = (
    "checkpoint_every",
    "eval_every",
    "eval_episodes",
    "eval_seed",
    "normalize",
    "zero_init_action",
    "ppo",
)


def _saved_config(out: Path) -> dict:
    path = out / "config.yaml"
    if not path.is_file():
        raise TrainConfigError(
            f"--resume {out}: no config.yaml there; pass the --out directory of an earlier run"
        )
    saved = yaml.safe_load(path.read_text()) or {}
    missing = sorted({"args", "n_envs", "env_kwargs", *_RESUMED_SECTIONS} - set(saved))
    if missing:
        raise TrainConfigError(
            f"{path} lacks {missing}: not a config.yaml of python -m training.train"
        )
    return saved


def resume_args(out: str | Path, timesteps: int | None = None, **changes) -> TrainArgs:
    """The :class:`TrainArgs` that resume the run in ``out``: its saved arguments, with a new
    budget ``timesteps`` if given and ``changes`` (e.g. ``progress_bar``) applied."""
    saved = _saved_config(Path(out))["args"]
    fields = {k: saved[k] for k in ("env", "robots", "timesteps", "seed", "config", "n_envs")}
    fields["num_envs"] = saved.get("num_envs")
    fields["overrides"] = tuple(saved.get("overrides", ()))
    # absent before the rllib backend (critic: before MAPPO)
    for name in ("backend", "policies", "num_env_runners", "critic"):
        if name in saved:
            fields[name] = saved[name]
    if timesteps is not None:
        fields["timesteps"] = timesteps
    return TrainArgs(**{**fields, **changes, "out": str(out), "resume": True})


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m training.train", description=__doc__.split("\n\n")[0]
    )
    parser.add_argument("--env", default="carry_v1", choices=ENV_IDS)
    parser.add_argument("--robots", type=int, default=2, choices=(2, 4))
    parser.add_argument("--timesteps", type=int, help="agent steps (required unless --resume)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", help="run directory (required unless --resume)")
    parser.add_argument(
        "--resume", metavar="RUN", help="go on with the run in RUN from its newest checkpoint"
    )
    parser.add_argument("--config", default=str(DEFAULT_CONFIG), help="hyperparameter YAML")
    parser.add_argument("--n-envs", type=int, help="environment processes")
    parser.add_argument(
        "--num-envs", type=int, help="teams per process, stepped together as one batch"
    )
    parser.add_argument("--device", default="auto", choices=("auto", "cpu", "cuda"))
    parser.add_argument(
        "--set", action="append", default=[], metavar="SECTION.KEY=VALUE", dest="overrides"
    )
    parser.add_argument("--no-progress-bar", action="store_true")
    parser.add_argument(
        "--backend", choices=BACKENDS, help="sb3 (default) or rllib; --resume takes the run's"
    )
    rllib = parser.add_argument_group("rllib backend")
    rllib.add_argument("--policies", choices=("shared", "per_agent"), help="default: the file's")
    rllib.add_argument("--num-env-runners", type=int, help="env runners (Ray actors)")
    rllib.add_argument("--ray-address", help="join this Ray cluster (default: start Ray here)")
    rllib.add_argument(
        "--critic",
        choices=("local", "central"),
        help="value function input: local (own observation, independent PPO) or central "
        "(the env's state(), MAPPO); default: the file's",
    )
    args = parser.parse_args(argv)
    if args.resume is None and (args.timesteps is None or args.out is None):
        parser.error("--timesteps and --out are required (or --resume RUN)")
    if args.resume is not None and args.out is not None:
        parser.error("--resume RUN writes into RUN; leave --out out")
    if args.resume is not None:
        given = [
            f for f in ("backend", "policies", "num_env_runners", "critic") if getattr(args, f)
        ]
        if given:
            parser.error(f"--resume takes {given} from the run's config.yaml; leave them out")
    try:
        if args.resume is not None:
            summary = train(
                resume_args(
                    args.resume,
                    args.timesteps,
                    device=args.device,
                    progress_bar=not args.no_progress_bar,
                    **({"ray_address": args.ray_address} if args.ray_address else {}),
                )
            )
        else:
            summary = train(
                TrainArgs(
                    env=args.env,
                    robots=args.robots,
                    timesteps=args.timesteps,
                    seed=args.seed,
                    out=args.out,
                    config=args.config,
                    overrides=tuple(args.overrides),
                    n_envs=args.n_envs,
                    num_envs=args.num_envs,
                    device=args.device,
                    progress_bar=not args.no_progress_bar,
                    backend=args.backend or "sb3",
                    policies=args.policies,
                    num_env_runners=args.num_env_runners,
                    ray_address=args.ray_address,
                    critic=args.critic,
                )
            )
    except (TrainConfigError, CheckpointError) as error:
        parser.error(str(error))
    print(json.dumps({k: v for k, v in summary.items() if k != "evaluations"}, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
