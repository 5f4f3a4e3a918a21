"""The RLlib backend of :mod:`training.train` (``--backend rllib``): PPO on RLlib's new API
stack (RLModule, Learner, EnvRunner), locally or on a Ray cluster.

::

    python -m training.train --backend rllib --env carry_v1 --robots 2 --timesteps N --seed S
        --out runs/NAME [--num-env-runners K] [--ray-address ADDR] [--policies shared|per_agent]
        [--critic local|central]
    python -m training.train --resume runs/NAME [--timesteps N] [--ray-address ADDR]

Each env runner steps ``num_envs`` copies of ``carry_v1`` through RLlib's own
``ParallelPettingZooEnv``. The agents map to one module (``policies: shared``, parameter
sharing as in the SB3 backend) or to one module each (``per_agent``); the module is
:class:`training.rllib_module.ResidualPPOModule`. The learner runs in this process.

``--critic`` (``rllib.critic``) picks what the value function reads: ``local`` (the default,
independent PPO) the agent's own observation; ``central`` (MAPPO) the env's global
``state()``, which :class:`training.rllib_env.StateObservationEnv` appends to each agent's
observation (``[obs | state]``, one ``Box``). The policy reads the agent's observation under
both, so evaluation (:class:`RllibPolicy`) needs no state. The learner is RLlib's PPO learner
unchanged: its GAE connector asks the module for the values, and the module answers from the
state.

Configuration: the YAML entry of the SB3 backend, read with the same meaning (table below),
plus an ``rllib`` section for what only RLlib has (:data:`RLLIB_DEFAULTS`).

=========================  =======================================================
YAML                       RLlib
=========================  =======================================================
ppo.learning_rate          ``lr``
ppo.gamma, ppo.gae_lambda  ``gamma``, ``lambda_``
ppo.clip_range             ``clip_param``
ppo.ent_coef, ppo.vf_coef  ``entropy_coeff``, ``vf_loss_coeff``
ppo.max_grad_norm          ``grad_clip`` (by global norm)
ppo.n_epochs               ``num_epochs``
ppo.batch_size             ``minibatch_size`` (agent steps)
ppo.n_steps                agent steps per copy and agent per rollout:
                           ``train_batch_size = n_steps · copies · n_robots``
ppo.policy_kwargs          ``net_arch`` (pi/vf), ``activation_fn``, ``log_std_init``
zero_init_action           the mean head starts at zero (the analytic controller)
normalize.obs, clip_obs    RLlib's ``MeanStdFilter`` connector (per agent)
=========================  =======================================================

``ppo.target_kl`` (SB3 stops the epochs early) has no RLlib counterpart and is not read; RLlib's
KL penalty is ``rllib.use_kl_loss`` / ``kl_target``. ``normalize.reward`` is not read either:
RLlib has no return normaliser, so the value function learns the raw returns
(``rllib.vf_clip_param`` is set to match their scale).

The run directory mirrors the SB3 backend's: ``config.yaml``, ``model/`` (the final algorithm
checkpoint, RLlib's ``save_to_path`` format), ``best_model/``, ``checkpoints/rllib_N_steps/``
(every ``checkpoint_every`` agent steps), ``tb/`` (TensorBoard), ``evaluations.json`` and
``summary.json``. Each checkpoint directory also holds ``coop_state.pkl`` (the evaluation
history, the driver's generators) and ``coop_manifest.json`` (size and SHA-256 of every file):
it is written under a temporary name and renamed into place when complete, and a file that is
missing, truncated or altered fails :func:`verify_checkpoint` with the file named.

``summary.json`` names the Ray instance the run used (``ray``: its GCS address, the
``--ray-address`` given, whether this run started the instance, its live nodes and CPUs) and
its throughput: ``env_steps_per_s`` over the training loop (collection and updates; Ray's
start, the evaluations and the checkpoints left out), ``collect_env_steps_per_s`` over the
iterations without the learner's update (``update_s``, timed around
``learner_group.update``: RLlib's own ``timers`` are moving averages that cannot be summed).
The learner runs torch on ``rllib.learner_threads`` threads (1 by default), restored after
the run.

``--resume`` rebuilds the algorithm from the run's ``config.yaml`` and restores the newest
checkpoint (``Algorithm.restore_from_path``): module weights, the optimiser's state, the
connectors' normaliser statistics and the step counters carry over, and the driver's
generators (the learner's minibatch shuffling) are restored; the env runners start new
episodes from freshly seeded copies.
"""

from __future__ import annotations

import hashlib
import json
import os
import pickle
import re
import shutil
import time
from collections.abc import Callable
from pathlib import Path
from typing import NamedTuple

import numpy as np

from training.checkpoints import CheckpointError, rng_state, set_rng_state
from training.common import CRITICS, TrainConfigError

__all__ = [
    "CRITICS",
    "POLICIES",
    "RLLIB_DEFAULTS",
    "WORKER_NICENESS",
    "RllibPolicy",
    "is_rllib_checkpoint",
    "latest_rllib_checkpoint",
    "ppo_config",
    "rllib_section",
    "train_rllib",
    "verify_checkpoint",
]

POLICIES = ("shared", "per_agent")
"""How the agents map to modules (``rllib.policies``)."""
RLLIB_DEFAULTS = {
    "policies": "shared",
    # local: each agent's value function reads its own observation (independent PPO);
    # central: it reads the env's state() (MAPPO)
    "critic": "local",
    "num_env_runners": 1,
    # a local Ray instance gets this many CPUs; None: one per env runner, at most the cores
    "num_cpus": None,
    # torch threads of the learner (in this process); None: torch's default, one per core.
    # With 2 threads the update of these small networks ran several times slower than with 1
    # on the loaded 2-core machine (docs/design.md, "Training on RLlib")
    "learner_threads": 1,
    # the value loss clipped at this squared error: the returns are not normalised here
    "vf_clip_param": 1000.0,
    "use_kl_loss": False,
    "kl_coeff": 0.2,
    "kl_target": 0.01,
}
"""The ``rllib`` section's keys and their defaults."""

# SB3's PPO defaults, so that a key the YAML leaves out means the same under both backends
_SB3_DEFAULTS = {
    "learning_rate": 3e-4,
    "n_steps": 2048,
    "batch_size": 64,
    "n_epochs": 10,
    "gamma": 0.99,
    "gae_lambda": 0.95,
    "clip_range": 0.2,
    "ent_coef": 0.0,
    "vf_coef": 0.5,
    "max_grad_norm": 0.5,
}
_PPO_TO_RLLIB = {
    "learning_rate": "lr",
    "gamma": "gamma",
    "gae_lambda": "lambda_",
    "clip_range": "clip_param",
    "ent_coef": "entropy_coeff",
    "vf_coef": "vf_loss_coeff",
    "max_grad_norm": "grad_clip",
    "n_epochs": "num_epochs",
    "batch_size": "minibatch_size",
}
WORKER_NICENESS = "RAY_worker_niceness"
"""The environment variable of Ray's worker niceness (15 when unset), read when Ray starts."""

_PPO_NOT_READ = {"policy", "target_kl", "n_steps", "policy_kwargs"}
_POLICY_KWARGS = {"net_arch", "activation_fn", "log_std_init"}
_CHECKPOINT = re.compile(r"^rllib_(\d+)_steps$")
MANIFEST = "coop_manifest.json"
STATE = "coop_state.pkl"


def rllib_section(
    entry: dict, policies: str | None, num_env_runners: int | None, critic: str | None = None
) -> dict:
    """The ``rllib`` section of a YAML entry with defaults filled in and the command line's
    ``--policies`` / ``--num-env-runners`` / ``--critic`` (when not None) applied. A run saved
    before ``critic`` existed reads ``local``."""
    section = dict(entry.get("rllib") or {})
    unknown = sorted(set(section) - set(RLLIB_DEFAULTS))
    if unknown:
        raise TrainConfigError(
            f"rllib section has unknown keys {unknown}; valid ones are {sorted(RLLIB_DEFAULTS)}"
        )
    section = {**RLLIB_DEFAULTS, **section}
    if policies is not None:
        section["policies"] = policies
    if num_env_runners is not None:
        section["num_env_runners"] = num_env_runners
    if critic is not None:
        section["critic"] = critic
    if section["policies"] not in POLICIES:
        raise TrainConfigError(
            f"rllib.policies must be one of {list(POLICIES)}, got {section['policies']!r}"
        )
    if section["critic"] not in CRITICS:
        raise TrainConfigError(
            f"rllib.critic must be one of {list(CRITICS)}, got {section['critic']!r}"
        )
    runners = section["num_env_runners"]
    if not (isinstance(runners, int) and runners >= 0):
        raise TrainConfigError(
            f"num_env_runners must be an integer ≥ 0 (0: sample in this process), got {runners!r}"
        )
    for key in ("num_cpus", "learner_threads"):
        value = section[key]
        if value is not None and not (
            isinstance(value, int) and not isinstance(value, bool) and value >= 1
        ):
            raise TrainConfigError(f"rllib.{key} must be an integer ≥ 1 or null, got {value!r}")
    return section


def _model_config(ppo: dict, zero_init_action: bool, critic: str, obs_size: int) -> dict:
    policy_kwargs = dict(ppo.get("policy_kwargs") or {})
    unknown = sorted(set(policy_kwargs) - _POLICY_KWARGS)
    if unknown:
        raise TrainConfigError(
            f"ppo.policy_kwargs {unknown} have no RLlib counterpart here; the RLlib "
            f"backend reads {sorted(_POLICY_KWARGS)}"
        )
    net_arch = policy_kwargs.get("net_arch", {"pi": [64, 64], "vf": [64, 64]})
    if isinstance(net_arch, list):
        net_arch = {"pi": net_arch, "vf": net_arch}
    if not (isinstance(net_arch, dict) and set(net_arch) == {"pi", "vf"}):
        raise TrainConfigError(
            f"ppo.policy_kwargs.net_arch must be a list of layer sizes or "
            f"{{pi: [...], vf: [...]}}, got {net_arch!r}"
        )
    activation = policy_kwargs.get("activation_fn", "Tanh")
    import torch

    if not (isinstance(activation, str) and hasattr(torch.nn, activation)):
        raise TrainConfigError(
            f"ppo.policy_kwargs.activation_fn {activation!r} is not a torch.nn module "
            "name (e.g. Tanh, ReLU)"
        )
    return {
        "pi_hiddens": [int(n) for n in net_arch["pi"]],
        "vf_hiddens": [int(n) for n in net_arch["vf"]],
        "activation": activation,
        "log_std_init": float(policy_kwargs.get("log_std_init", 0.0)),
        "zero_init_action": bool(zero_init_action),
        "critic": critic,
        # the policy's input, the first obs_size entries (central: the state follows them)
        "obs_size": int(obs_size),
    }


def _to_shared(agent_id, episode=None, **kwargs) -> str:
    return "shared"


def _to_own(agent_id, episode=None, **kwargs) -> str:
    return agent_id


def _mean_std_filter(clip: float):
    def build(env=None, spaces=None, device=None):
        from ray.rllib.connectors.env_to_module import MeanStdFilter

        return MeanStdFilter(multi_agent=True, clip_by_value=clip)

    return build


def ppo_config(entry: dict, env_kwargs: dict, section: dict, seed: int, num_envs: int, device: str):
    """The ``PPOConfig`` of a resolved YAML ``entry`` (module docstring's table)."""
    from ray.rllib.algorithms.ppo import PPOConfig
    from ray.rllib.core.rl_module.multi_rl_module import MultiRLModuleSpec
    from ray.rllib.core.rl_module.rl_module import RLModuleSpec

    from coop_envs.envs.config import EnvConfig
    from coop_envs.envs.observations import observation_size
    from training.rllib_env import CRITIC_ENVS
    from training.rllib_module import ResidualPPOModule

    ppo = dict(entry["ppo"])
    unknown = sorted(set(ppo) - set(_PPO_TO_RLLIB) - _PPO_NOT_READ)
    if unknown:
        raise TrainConfigError(
            f"ppo keys {unknown} have no RLlib counterpart; the RLlib backend reads "
            f"{sorted(set(_PPO_TO_RLLIB) | {'n_steps', 'policy_kwargs'})} (and the "
            "rllib section)"
        )
    ppo = {**_SB3_DEFAULTS, **ppo}
    n_robots = int(env_kwargs["n_robots"])
    copies = max(section["num_env_runners"], 1) * num_envs
    train_batch = int(ppo["n_steps"]) * copies * n_robots  # agent steps, as SB3's rollout
    training = {rllib: ppo[sb3] for sb3, rllib in _PPO_TO_RLLIB.items()}
    if training["minibatch_size"] > train_batch:
        raise TrainConfigError(
            f"ppo.batch_size {training['minibatch_size']} exceeds the rollout of "
            f"{train_batch} agent steps (n_steps · copies · n_robots)"
        )
    agents = [f"humanoid_{i}" for i in range(n_robots)]
    if section["policies"] == "shared":
        module_ids, mapping = ["shared"], _to_shared
    else:
        module_ids, mapping = agents, _to_own
    # an agent's observation size depends on the robot count, the env's version and the robot
    # alone: no environment is built here (training.train has built one to check env_kwargs;
    # the env runners build their own)
    cfg = EnvConfig.from_kwargs(**env_kwargs)
    obs_size = observation_size(cfg.n_robots, cfg.version, cfg.robot)
    model_config = _model_config(ppo, entry["zero_init_action"], section["critic"], obs_size)
    spec = MultiRLModuleSpec(
        rl_module_specs={
            m: RLModuleSpec(module_class=ResidualPPOModule, model_config=model_config)
            for m in module_ids
        }
    )
    norm = entry["normalize"]
    runners = {
        "num_env_runners": section["num_env_runners"],
        "num_envs_per_env_runner": num_envs,
        "num_cpus_per_env_runner": 1,
        # wait for the runners however long a rollout takes: RLlib's 60 s default returned an
        # empty iteration (no samples, no metrics) when one runner's 512 env steps took longer
        # on a loaded 2-core machine; a runner that dies is still reported by Ray
        "sample_timeout_s": None,
    }
    if norm["obs"]:
        runners["env_to_module_connector"] = _mean_std_filter(float(norm["clip_obs"]))
    return (
        PPOConfig()
        .environment(CRITIC_ENVS[section["critic"]][0], env_config=dict(env_kwargs))
        .env_runners(**runners)
        .multi_agent(
            policies=set(module_ids), policy_mapping_fn=mapping, count_steps_by="agent_steps"
        )
        .rl_module(rl_module_spec=spec)
        .learners(num_learners=0, num_gpus_per_learner=1 if device == "cuda" else 0)
        .training(
            **training,
            grad_clip_by="global_norm",
            train_batch_size_per_learner=train_batch,
            vf_clip_param=float(section["vf_clip_param"]),
            use_kl_loss=bool(section["use_kl_loss"]),
            kl_coeff=float(section["kl_coeff"]),
            kl_target=float(section["kl_target"]),
        )
        .debugging(seed=seed)
        .reporting(metrics_num_episodes_for_smoothing=20)
    )


# ------------------------------------------------------------------ checkpoints
def _sha256(path: Path) -> str:
    digest = hashlib.sha256()
    with path.open("rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def _save(algo, path: Path, state: dict) -> Path:
    """``algo.save_to_path`` into ``path`` with ``state`` and the manifest, renamed into place
    when complete (a kill while writing leaves only ``.NAME.partial``)."""
    temporary = path.with_name(f".{path.name}.partial")
    shutil.rmtree(temporary, ignore_errors=True)
    # absolute: RLlib hands the path to pyarrow, which takes a relative one for a URI without
    # a scheme and refuses it (``--out runs/NAME`` failed at the first save)
    algo.save_to_path(str(temporary.resolve()))
    with (temporary / STATE).open("wb") as f:
        pickle.dump(state, f)
    files = sorted(p for p in temporary.rglob("*") if p.is_file())
    manifest = {
        str(p.relative_to(temporary)): {"bytes": p.stat().st_size, "sha256": _sha256(p)}
        for p in files
    }
    (temporary / MANIFEST).write_text(json.dumps(manifest, indent=1))
    if path.exists():
        shutil.rmtree(path)
    os.replace(temporary, path)
    return path


def is_rllib_checkpoint(path: str | Path) -> bool:
    """Whether ``path`` is a directory this backend saved (``model/``, a checkpoint)."""
    return (Path(path) / MANIFEST).is_file()


def latest_rllib_checkpoint(directory: str | Path) -> Path | None:
    """The newest ``rllib_N_steps`` directory in ``directory`` (by N), or None. Directories
    are renamed into place only once complete, so a run killed while saving leaves the one
    before as the newest."""
    directory = Path(directory)
    if not directory.is_dir():
        return None
    found = [
        (int(m.group(1)), p)
        for p in directory.iterdir()
        if p.is_dir() and (m := _CHECKPOINT.match(p.name)) is not None
    ]
    return max(found)[1] if found else None


def verify_checkpoint(path: str | Path) -> dict:
    """Check every file of a checkpoint directory against its manifest; returns its
    ``coop_state.pkl``.

    Raises:
        CheckpointError: the manifest or a file is missing, a file's size or checksum differs
            (truncated or altered); the message names the file.
    """
    path = Path(path)
    manifest_path = path / MANIFEST
    hint = "delete this checkpoint directory to resume from the one before"
    if not manifest_path.is_file():
        raise CheckpointError(f"checkpoint file {manifest_path} is missing; {hint}")
    try:
        manifest = json.loads(manifest_path.read_text())
    except (OSError, ValueError) as error:
        raise CheckpointError(
            f"checkpoint file {manifest_path} is damaged ({error}); {hint}"
        ) from None
    for name, expected in manifest.items():
        file = path / name
        if not file.is_file():
            raise CheckpointError(f"checkpoint file {file} is missing; {hint}")
        size = file.stat().st_size
        if size != expected["bytes"]:
            raise CheckpointError(
                f"checkpoint file {file} is truncated or damaged ({size} bytes, "
                f"{expected['bytes']} written); {hint}"
            )
        if _sha256(file) != expected["sha256"]:
            raise CheckpointError(
                f"checkpoint file {file} is damaged (its SHA-256 differs from the one "
                f"written); {hint}"
            )
    with (path / STATE).open("rb") as f:
        return pickle.load(f)


# ------------------------------------------------------------------ the policy outside RLlib
class RllibPolicy:
    """The deterministic policy of a saved algorithm, as a function (n_agents, obs) →
    (n_agents, 22) in [−1, 1]: each agent's observation through its ``MeanStdFilter``
    statistics (without updating them), then its module's mean action.

    Needs ray installed, not running."""

    def __init__(self, modules: dict, mapping: dict, filters: dict) -> None:
        self.modules = modules  # module id → ResidualPPOModule
        self.mapping = mapping  # agent → module id
        self.filters = filters  # agent → ray.rllib.utils.filter.MeanStdFilter (or absent)

    @classmethod
    def from_algorithm(cls, algo, agents: list[str]) -> RllibPolicy:
        mapping = {a: algo.config.policy_mapping_fn(a, None) for a in agents}
        modules = {m: algo.get_module(m) for m in set(mapping.values())}
        state = algo.env_runner.get_state(components="env_to_module_connector")
        connector = state.get("env_to_module_connector", {})
        return cls(modules, mapping, _filters(connector, _obs_sizes(modules, mapping)))

    @classmethod
    def from_checkpoint(cls, path: str | Path, agents: list[str]) -> RllibPolicy:
        from ray.rllib.core.rl_module.rl_module import RLModule

        path = Path(path).resolve()  # absolute, as for _save
        verify_checkpoint(path)
        root = path / "learner_group" / "learner" / "rl_module"
        module_ids = sorted(p.name for p in root.iterdir() if p.is_dir())
        mapping = {a: "shared" if module_ids == ["shared"] else a for a in agents}
        modules = {m: RLModule.from_checkpoint(root / m) for m in set(mapping.values())}
        connector = path / "env_runner" / "env_to_module_connector" / "MeanStdFilter"
        filters = {}
        if connector.is_dir():
            with (connector / "state.pkl").open("rb") as f:
                filters = _filters({"MeanStdFilter": pickle.load(f)}, _obs_sizes(modules, mapping))
        return cls(modules, mapping, filters)

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        import torch

        actions = []
        with torch.no_grad():
            for i, agent in enumerate(self.mapping):
                x = obs[i]
                if agent in self.filters:
                    x = self.filters[agent](x, update=False)
                module = self.modules[self.mapping[agent]]
                mean = module.deterministic_action(torch.as_tensor(x, dtype=torch.float32)[None])
                actions.append(mean[0].numpy())
        return np.clip(np.stack(actions), -1.0, 1.0)


def _obs_sizes(modules: dict, mapping: dict) -> dict:
    """Agent → the size of its own observation, the policy's input (``critic: central``
    appends the state to it; a module saved before ``obs_size`` existed reads all of it)."""
    sizes = {}
    for agent, module_id in mapping.items():
        module = modules[module_id]
        sizes[agent] = int(module.model_config.get("obs_size", module.observation_space.shape[0]))
    return sizes


def _filters(connector_state: dict, obs_sizes: dict) -> dict:
    """Each agent's ``MeanStdFilter`` restricted to its own observation: the first
    ``obs_sizes[agent]`` entries of the statistics (all of them under ``critic: local``; under
    ``central`` the state's entries follow and serve only the critic)."""
    from ray.rllib.utils.filter import MeanStdFilter, RunningStat

    filters = {}
    for agent, state in (connector_state.get("MeanStdFilter") or {}).items():
        n = obs_sizes[agent]
        f = MeanStdFilter(
            (n,),
            demean=state["de_mean_to_zero"],
            destd=state["de_std_to_one"],
            clip=state["clip_by_value"],
        )
        (stats,) = state["running_stats"]  # one Box observation
        stats = RunningStat.from_state(stats)
        for name in ("mean_array", "mean_delta_array", "sum_sq_diff_array"):
            setattr(stats, name, getattr(stats, name)[:n])
        stats.sum_sq_diff_delta_array = stats.sum_sq_diff_delta_array[:n]
        f.running_stats = stats
        filters[agent] = f
    return filters


# ------------------------------------------------------------------ training
def _agent_steps(result: dict) -> int:
    lifetime = result["env_runners"].get("num_agent_steps_sampled_lifetime", {})
    return int(sum(lifetime.values()))


def _start_ray(address: str | None, section: dict) -> bool:
    """Join ``address`` or start a local instance; returns whether this call started it."""
    import ray

    if ray.is_initialized():  # e.g. a test's instance
        return False
    runtime_env = {"env_vars": {"OPENBLAS_NUM_THREADS": "1"}}  # see docs/design.md, "Speed"
    if address is not None:
        ray.init(address=address, runtime_env=runtime_env)
        return True
    cores = os.cpu_count() or 1
    cpus = section["num_cpus"] or min(max(section["num_env_runners"], 1), cores)
    if section["num_env_runners"] > cpus:
        raise TrainConfigError(
            f"{section['num_env_runners']} env runners need as many CPUs, but the "
            f"local Ray instance has {cpus} (rllib.num_cpus, at most {cores} cores "
            "here); use fewer runners or --ray-address to join a cluster"
        )
    # Ray starts its worker processes at niceness 15 unless RAY_worker_niceness says otherwise,
    # so the env runners yield to any other work on the machine while the learner (in this
    # process) does not. A local instance runs them at the driver's priority; a value already
    # in the environment wins (docs/design.md, "Training on RLlib").
    os.environ.setdefault(WORKER_NICENESS, "0")
    ray.init(num_cpus=cpus, include_dashboard=False, runtime_env=runtime_env)
    return True


def _cluster(address: str | None, connected: bool) -> dict:
    """Which Ray instance the run uses, for ``summary.json``: its GCS address, the
    ``--ray-address`` given, whether this run started it (a new local instance; False when it
    joined a cluster or found one initialised in this process), and its live nodes and CPUs."""
    import ray

    return {
        "gcs_address": ray.get_runtime_context().gcs_address,
        "address": address,
        "started": connected and address is None,
        "nodes": sum(1 for node in ray.nodes() if node["Alive"]),
        "cpus": float(ray.cluster_resources().get("CPU", 0.0)),
    }


def _time_updates(algo) -> list[float]:
    """Wrap ``algo.learner_group.update`` (PPO's learner step, in this process) so that the
    returned one-item list accumulates its wall time. RLlib's own ``timers`` in the results
    are exponential moving averages (coefficient 0.01) that stay near the first iteration's
    value, so they cannot be summed."""
    total = [0.0]
    update = algo.learner_group.update

    def timed(*args, **kwargs):
        t0 = time.perf_counter()
        try:
            return update(*args, **kwargs)
        finally:
            total[0] += time.perf_counter() - t0

    algo.learner_group.update = timed
    return total


class _Board:
    """TensorBoard scalars in ``tb/RLlib_K`` (SB3's layout: one numbered folder per run)."""

    def __init__(self, directory: Path) -> None:
        from torch.utils.tensorboard import SummaryWriter

        k = 1
        while (directory / f"RLlib_{k}").exists():
            k += 1
        self.writer = SummaryWriter(str(directory / f"RLlib_{k}"))

    def write(self, values: dict, step: int) -> None:
        for key, value in values.items():
            if value is not None and np.isfinite(value):
                self.writer.add_scalar(key, float(value), step)
        self.writer.flush()

    def close(self) -> None:
        self.writer.close()


def _scalars(result: dict) -> dict:
    runners = result["env_runners"]
    returns = runners.get("agent_episode_returns_mean") or {}
    out = {
        "rollout/ep_rew_mean": float(np.mean(list(returns.values()))) if returns else None,
        "rollout/ep_len_mean": runners.get("episode_len_mean"),
    }
    names = (
        "policy_loss",
        "vf_loss",
        "entropy",
        "mean_kl_loss",
        "vf_explained_var",
        "total_loss",
        "curr_kl_coeff",
    )
    for module, stats in result.get("learners", {}).items():
        if module == "__all_modules__":
            continue
        for name in names:
            if name in stats:
                out[f"train/{module}/{name}"] = stats[name]
    return out


class _Driver:
    """What the driver keeps between iterations: the agent steps, the evaluation history and
    its best return, and the time of the side tasks (evaluations, checkpoints) that the
    throughput leaves out; a resumed run starts from its checkpoint's ``saved`` state."""

    def __init__(self, algo, agents: list[str], out: Path, board, evaluate, saved) -> None:
        self.algo, self.agents, self.out, self.board = algo, agents, out, board
        self._evaluate = evaluate
        self.history, self.best, self.resumed_from = [], -np.inf, None
        if saved is not None:
            self.history, self.best = list(saved["history"]), saved["best"]
            self.resumed_from = int(saved["agent_steps"])
        self.agent_steps = self.resumed_from or 0
        self.side_s = {"evaluation_s": 0.0, "checkpoint_s": 0.0}

    def state(self) -> dict:
        """The ``coop_state.pkl`` of a checkpoint."""
        return {
            "rng": rng_state(),
            "history": self.history,
            "best": self.best,
            "agent_steps": self.agent_steps,
        }

    def evaluation(self) -> None:
        """Evaluate the deterministic policy, log and keep the row; save the best model."""
        t0 = time.perf_counter()
        steps = self.agent_steps
        row = self._evaluate(RllibPolicy.from_algorithm(self.algo, self.agents), steps)
        self.board.write({f"eval/{k}": v for k, v in row.items() if k != "timesteps"}, steps)
        self.history.append(row)
        (self.out / "evaluations.json").write_text(json.dumps(self.history, indent=2))
        if row["return_mean"] > self.best:
            self.best = row["return_mean"]
            _save(self.algo, self.out / "best_model", self.state())
        self.side_s["evaluation_s"] += time.perf_counter() - t0

    def checkpoint(self) -> None:
        t0 = time.perf_counter()
        _save(self.algo, self.out / "checkpoints" / f"rllib_{self.agent_steps}_steps", self.state())
        self.side_s["checkpoint_s"] += time.perf_counter() - t0


def _restore(algo, checkpoint: Path, saved: dict) -> None:
    """The checkpoint's algorithm state into ``algo``, then the driver's generators."""
    try:
        algo.restore_from_path(str(Path(checkpoint).resolve()))
    except Exception as error:  # RLlib raises many kinds; the files were verified
        raise CheckpointError(
            f"checkpoint {checkpoint} does not restore into this run's algorithm "
            f"({type(error).__name__}: {error})"
        ) from error
    set_rng_state(saved["rng"])


class _Loop(NamedTuple):
    """The training loop's throughput accounting (module docstring)."""

    wall_s: float  # [s] the loop, side tasks left out
    env_steps: int  # environment steps the loop sampled
    collect_s: float  # [s] the iterations without the learner's update
    collected: int  # environment steps sampled in those
    update_s: float  # [s] the learner's updates


def _train_loop(algo, driver: _Driver, timesteps: int, entry: dict) -> _Loop:
    """``algo.train()`` until ``timesteps`` agent steps, with the periodic evaluations and
    checkpoints of ``entry``; logs each iteration's scalars and throughput."""
    every_eval = max(int(entry["eval_every"]), 1)
    every_checkpoint = max(int(entry["checkpoint_every"]), 1)
    next_eval = (driver.agent_steps // every_eval + 1) * every_eval
    next_checkpoint = (driver.agent_steps // every_checkpoint + 1) * every_checkpoint
    side_s = driver.side_s
    if entry["eval_episodes"] and not driver.history:
        driver.evaluation()  # step 0: the starting policy
    env_steps0 = None
    collect_s, collected = 0.0, 0
    update_s = _time_updates(algo)
    wall0 = time.perf_counter()
    while driver.agent_steps < timesteps:
        t0, update0 = time.perf_counter(), update_s[0]
        result = algo.train()
        iteration_s = time.perf_counter() - t0
        driver.agent_steps = agent_steps = _agent_steps(result)
        env_steps = int(result["env_runners"]["num_env_steps_sampled_lifetime"])
        sampled = int(result["env_runners"].get("num_env_steps_sampled", 0))
        if env_steps0 is None:
            env_steps0 = env_steps - sampled
        # the iteration without the learner's update: sampling, weight broadcast, metrics
        collect_s += iteration_s - (update_s[0] - update0)
        collected += sampled
        wall = time.perf_counter() - wall0 - sum(side_s.values())
        throughput = {
            "throughput/env_steps_per_s": (env_steps - env_steps0) / max(wall, 1e-9),
            "throughput/collect_env_steps_per_s": collected / max(collect_s, 1e-9),
            "throughput/iteration_s": iteration_s,
            "throughput/update_s": update_s[0] - update0,
        }
        driver.board.write({**_scalars(result), **throughput}, agent_steps)
        if entry["eval_episodes"] and agent_steps >= next_eval:
            next_eval = (agent_steps // every_eval + 1) * every_eval
            driver.evaluation()
        if agent_steps >= next_checkpoint:
            next_checkpoint = (agent_steps // every_checkpoint + 1) * every_checkpoint
            driver.checkpoint()
    wall = time.perf_counter() - wall0 - sum(side_s.values())
    env_steps_run = 0 if env_steps0 is None else env_steps - env_steps0
    return _Loop(wall, env_steps_run, collect_s, collected, update_s[0])


def train_rllib(
    args,
    entry: dict,
    env_kwargs: dict,
    out: Path,
    resolved: dict,
    checkpoint: Path | None,
    evaluate: Callable,
) -> dict:
    """Run the RLlib backend (module docstring) and write its outputs; returns the summary.

    Args:
        args: the :class:`training.train.TrainArgs`.
        entry: the resolved YAML entry; ``resolved["rllib"]`` its resolved ``rllib`` section.
        checkpoint: the checkpoint directory to resume from, or None to start anew.
        evaluate: ``evaluate(policy, timesteps) -> row`` (the SB3 backend's evaluation).
    """
    import ray
    import torch
    from ray import tune

    section = resolved["rllib"]
    saved = verify_checkpoint(checkpoint) if checkpoint is not None else None  # before Ray
    started = _start_ray(args.ray_address, section)
    board = None
    algo = None
    threads = torch.get_num_threads()
    try:
        if section["learner_threads"] is not None:
            torch.set_num_threads(section["learner_threads"])
        cluster = _cluster(args.ray_address, started)
        from training.rllib_env import CRITIC_ENVS

        tune.register_env(*CRITIC_ENVS[section["critic"]])
        config = ppo_config(
            entry, env_kwargs, section, args.seed, resolved["num_envs"], resolved["device"]
        )
        algo = config.build_algo()
        agents = [f"humanoid_{i}" for i in range(int(env_kwargs["n_robots"]))]
        if checkpoint is not None:
            _restore(algo, checkpoint, saved)
        board = _Board(out / "tb")
        driver = _Driver(algo, agents, out, board, evaluate, saved)
        loop = _train_loop(algo, driver, args.timesteps, entry)
        _save(algo, out / "model", driver.state())
    finally:
        torch.set_num_threads(threads)
        if board is not None:
            board.close()
        if algo is not None:
            algo.stop()
        if started:
            ray.shutdown()
    summary = _summary(driver, section, resolved, cluster, loop)
    (out / "summary.json").write_text(json.dumps(summary, indent=2))
    return summary


def _summary(driver: _Driver, section: dict, resolved: dict, cluster: dict, loop: _Loop) -> dict:
    """``summary.json`` (module docstring)."""
    copies = max(section["num_env_runners"], 1) * resolved["num_envs"]
    n_agents = len(driver.agents)
    return {
        "backend": "rllib",
        "resumed_from": driver.resumed_from,
        "agent_steps": driver.agent_steps,
        "env_steps": driver.agent_steps // n_agents,
        "num_env_runners": section["num_env_runners"],
        "num_envs": resolved["num_envs"],
        "policies": section["policies"],
        "critic": section["critic"],
        "slots": copies * n_agents,
        "device": resolved["device"],
        "ray": cluster,
        "wall_s": loop.wall_s,
        "evaluation_s": driver.side_s["evaluation_s"],
        "checkpoint_s": driver.side_s["checkpoint_s"],
        "env_steps_per_s": loop.env_steps / max(loop.wall_s, 1e-9),
        "collect_env_steps_per_s": loop.collected / max(loop.collect_s, 1e-9),
        "collect_s": loop.collect_s,
        "update_s": loop.update_s,
        "evaluations": driver.history,
    }
