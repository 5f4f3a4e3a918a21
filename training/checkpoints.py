"""Checkpoints a killed training run resumes from, for :mod:`training.train`.

A checkpoint at ``N`` agent steps is three files in ``RUN/checkpoints/``:

* ``ppo_N_steps.zip``: the PPO model (SB3's format: policy and value weights, the optimiser's
  state, ``num_timesteps`` and the hyperparameters);
* ``ppo_vecnormalize_N_steps.pkl``: the observation/return normaliser's statistics (when the
  run normalises);
* ``ppo_state_N_steps.pkl``: what SB3 does not save: the random-number generators of torch,
  numpy and Python at that step, and the training callbacks' own state (the evaluation history,
  the best return, the step of the next evaluation).

Each file is written to a temporary name and renamed into place, and the state file comes
last: a run killed while it writes leaves at most a stray temporary file, and
:func:`latest_checkpoint` only takes steps whose three files are all there. A checkpoint that
is complete but damaged (truncated or overwritten on disk) makes :func:`load_checkpoint` raise
:class:`CheckpointError` naming the file.

What a resumed run does not restore: the environment copies start new episodes (an episode in
progress at the kill is lost; the copies are reseeded by SB3 exactly as at the run's start).
"""

from __future__ import annotations

import os
import pickle
import random
import re
import zipfile
from pathlib import Path

import numpy as np

from training.paths import normalizer_path

__all__ = [
    "CheckpointError",
    "latest_checkpoint",
    "load_checkpoint",
    "model_path",
    "rng_state",
    "save_checkpoint",
    "set_rng_state",
    "state_path",
]

_PREFIX = "ppo"
_MODEL = re.compile(rf"^{_PREFIX}_(\d+)_steps\.zip$")


class CheckpointError(RuntimeError):
    """A checkpoint is missing or cannot be read; the message names the file."""


def model_path(directory: str | Path, steps: int) -> Path:
    """``DIR/ppo_N_steps.zip``."""
    return Path(directory) / f"{_PREFIX}_{int(steps)}_steps.zip"


def state_path(model: str | Path) -> Path:
    """The state file beside a checkpoint's ``ppo_N_steps.zip``: ``ppo_state_N_steps.pkl``."""
    model = Path(model)
    steps = _MODEL.match(model.name)
    if steps is None:
        raise ValueError(f"{model} is not a checkpoint name ({_PREFIX}_N_steps.zip)")
    return model.with_name(f"{_PREFIX}_state_{steps.group(1)}_steps.pkl")


def rng_state() -> dict:
    """The generators a PPO update draws from: torch (CPU and, if present, CUDA), numpy's
    global generator and Python's ``random``."""
    import torch

    state = {
        "torch": torch.get_rng_state(),
        # the legacy global generator is the one SB3 seeds (set_random_seed) and draws from
        "numpy": np.random.get_state(),  # noqa: NPY002
        "python": random.getstate(),
    }
    if torch.cuda.is_available():
        state["torch_cuda"] = torch.cuda.get_rng_state_all()
    return state


def set_rng_state(state: dict) -> None:
    """Restore what :func:`rng_state` returned."""
    import torch

    torch.set_rng_state(state["torch"])
    np.random.set_state(state["numpy"])  # noqa: NPY002 (SB3's legacy global generator)
    random.setstate(state["python"])
    if "torch_cuda" in state and torch.cuda.is_available():
        torch.cuda.set_rng_state_all(state["torch_cuda"])


def _replace_into(path: Path, write) -> None:
    """``write(temporary_path)``, then rename the result to ``path`` (atomic on POSIX)."""
    temporary = path.with_name(f".{path.stem}.partial{path.suffix}")
    write(temporary)
    os.replace(temporary, path)


def save_checkpoint(model, directory: str | Path, callbacks_state: dict) -> Path:
    """Write the checkpoint of ``model`` at its ``num_timesteps`` (module docstring); returns
    the model file's path."""
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    path = model_path(directory, model.num_timesteps)
    _replace_into(path, model.save)
    normalizer = model.get_vec_normalize_env()
    if normalizer is not None:
        _replace_into(normalizer_path(path), lambda p: normalizer.save(str(p)))
    state = {"rng": rng_state(), "callbacks": callbacks_state, "num_timesteps": model.num_timesteps}

    def dump(p: Path) -> None:
        with p.open("wb") as f:
            pickle.dump(state, f)

    _replace_into(state_path(path), dump)
    return path


def latest_checkpoint(directory: str | Path, normalized: bool) -> Path | None:
    """The newest complete checkpoint in ``directory`` (its model file), or None.

    Complete: the model, the state and, for a run that normalises, the normaliser file.
    """
    directory = Path(directory)
    if not directory.is_dir():
        return None
    found = []
    for path in directory.iterdir():
        match = _MODEL.match(path.name)
        if match is None or not state_path(path).is_file():
            continue
        if normalized and not normalizer_path(path).is_file():
            continue
        found.append((int(match.group(1)), path))
    return max(found)[1] if found else None


def _damaged(path: Path, error: Exception) -> CheckpointError:
    return CheckpointError(
        f"checkpoint file {path} is damaged or truncated ({type(error).__name__}: {error}); "
        "delete this checkpoint's files (ppo_*_N_steps.*) to resume from the one before"
    )


def load_checkpoint(path: str | Path, env, device: str = "auto"):
    """The PPO model of the checkpoint ``path`` on ``env`` (wrapped in its saved normaliser
    when there is one) and the saved state dict (``rng``, ``callbacks``, ``num_timesteps``).

    The generators are *not* restored here: SB3 reseeds them while it sets the model up, so
    the caller restores them (:func:`set_rng_state`) right before training goes on.

    Raises:
        CheckpointError: a file of the checkpoint is missing, truncated or not what it should
            be; the message names it.
    """
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecNormalize

    path = Path(path)
    state_file = state_path(path)
    for required in (path, state_file):
        if not required.is_file():
            raise CheckpointError(f"checkpoint file {required} is missing")
    try:
        with state_file.open("rb") as f:
            state = pickle.load(f)
        if not {"rng", "callbacks", "num_timesteps"} <= set(state):
            raise KeyError(f"expected keys rng, callbacks, num_timesteps; got {sorted(state)}")
    except (OSError, EOFError, pickle.UnpicklingError, KeyError, TypeError) as error:
        raise _damaged(state_file, error) from None
    stats = normalizer_path(path)
    if stats.is_file():
        try:
            env = VecNormalize.load(str(stats), env)
        except (OSError, EOFError, pickle.UnpicklingError, AttributeError, ValueError) as error:
            raise _damaged(stats, error) from None
    try:
        with zipfile.ZipFile(path) as archive:  # a truncated file fails here, before SB3
            bad = archive.testzip()
            members = set(archive.namelist())
        # a file cut inside an uncompressed inner archive (SB3 stores the torch files as zips)
        # can read as that inner archive: SB3's own members must be there
        if not {"data", "policy.pth"} <= members:
            raise zipfile.BadZipFile("SB3's 'data' and 'policy.pth' members are missing")
        if bad is not None:
            raise zipfile.BadZipFile(f"member {bad!r} fails its CRC check")
        model = PPO.load(path, env=env, device=device)
    except (OSError, EOFError, zipfile.BadZipFile, KeyError, ValueError, RuntimeError) as error:
        raise _damaged(path, error) from None
    if model.num_timesteps != state["num_timesteps"]:
        raise CheckpointError(
            f"checkpoint file {state_file} belongs to step {state['num_timesteps']}, but "
            f"{path} holds a model at step {model.num_timesteps}"
        )
    return model, state
