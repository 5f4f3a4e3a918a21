"""Training on a subset of the 22 action components (the YAML's ``action_components``).

A policy trained with ``action_components: [internal_force.x, force_gain]`` outputs only those
components; every other component of the environment's action is zero, that is, the analytic
controller's own command. The environment and its action space stay v1's; the subset lives in
the training adapter (:class:`training.vec_env.ActionSubsetVecEnv`) and in the evaluation's
policy function (:func:`training.evaluate.policy_function`), both read from the run's
``config.yaml``.

Why: a component whose bound is zero still has exploration noise, and PPO's probability ratio,
its clipping and its KL early stop count every component. With 22 components of which a few
act, most of each update's trust region goes to the noise of the ones that do nothing
(docs/design.md, "Training on carry_v1: the second round").
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from coop_envs.envs.config import ACTION_SIZE
from coop_envs.sensitivity import component_names

__all__ = ["expand_actions", "resolve_components"]


def resolve_components(spec: Sequence[int | str] | None) -> tuple[int, ...] | None:
    """The component indices of ``spec`` (indices 0–21 or names such as ``internal_force.x``,
    :func:`coop_envs.sensitivity.component_names`), sorted; None for None (all 22).

    Raises:
        ValueError: not a list, empty, an unknown name or index, or a component twice.
    """
    if spec is None:
        return None
    if isinstance(spec, (str, bytes)) or not isinstance(spec, Sequence):
        raise ValueError(
            f"action_components must be a list of component names or indices (or null for all "
            f"{ACTION_SIZE}), got {spec!r}"
        )
    if not spec:
        raise ValueError("action_components is empty; give at least one component, or null")
    names = component_names()
    indices = []
    for item in spec:
        if isinstance(item, str):
            if item not in names:
                raise ValueError(
                    f"action_components: unknown component {item!r}; the components are {names}"
                )
            indices.append(names.index(item))
        elif isinstance(item, (int, np.integer)) and not isinstance(item, bool):
            if not 0 <= item < ACTION_SIZE:
                raise ValueError(f"action_components: index {item} is not in 0–{ACTION_SIZE - 1}")
            indices.append(int(item))
        else:
            raise ValueError(f"action_components: {item!r} is neither a name nor an index")
    if len(set(indices)) != len(indices):
        raise ValueError(f"action_components names a component twice: {list(spec)}")
    return tuple(sorted(indices))


def expand_actions(actions: np.ndarray, components: tuple[int, ...]) -> np.ndarray:
    """(n, k) actions on ``components`` → (n, 22), zero elsewhere."""
    actions = np.asarray(actions)
    if actions.ndim != 2 or actions.shape[1] != len(components):
        raise ValueError(
            f"expected (n, {len(components)}) actions for components {list(components)}, got "
            f"{actions.shape}"
        )
    full = np.zeros((actions.shape[0], ACTION_SIZE), dtype=actions.dtype)
    full[:, components] = actions
    return full
