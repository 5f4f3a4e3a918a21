"""From the policy's output to the environment's action: the YAML's ``action_components`` and
``action_prior``.

``action_components: [internal_force.x, force_gain]`` trains a policy that outputs only those
components; every other component of the environment's action is zero, that is, the analytic
controller's own command. ``action_prior: ["0:internal_force.x=-0.5",
"1:internal_force.x=0.5"]`` adds a fixed residual per agent (``AGENT:COMPONENT=VALUE``, as
``python -m training.constant --action`` takes it) to what the policy sends: with
``zero_init_action`` the run starts from that constant instead of from the analytic controller,
and the policy learns what the constant lacks. The sum is clipped to [−1, 1] (the action space).

The environment and its action space stay v1's; both keys live in the training adapter
(:class:`training.vec_env.ActionMapVecEnv`) and in the evaluation's policy function
(:func:`training.evaluate.policy_function`), both read from the run's ``config.yaml``, so an
evaluated policy is the prior plus the network, as it was trained.

Why: a component whose bound is zero still has exploration noise, and PPO's probability ratio,
its clipping and its KL early stop count every component. With 22 components of which a few
act, most of each update's trust region goes to the noise of the ones that do nothing. And the
constant that lowers the touch-down spike most needs opposite signs on the two agents of a
label, which a shared policy started at zero did not find (docs/experiments/carry-v1-round-2.md
and carry-v1-round-3.md).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from coop_envs.envs.config import ACTION_SIZE
from coop_envs.sensitivity import component_names

__all__ = [
    "component_index",
    "expand_actions",
    "parse_assignment",
    "resolve_components",
    "resolve_prior",
]


def component_index(item: int | str, context: str) -> int:
    """The index of action component ``item``: an index 0–21, its decimal text, or a name of
    :func:`coop_envs.sensitivity.component_names` (``internal_force.x``).

    Raises:
        ValueError: no such component; the message starts with ``context``.
    """
    names = component_names()
    if isinstance(item, str):
        text = item.strip()
        if text in names:
            return names.index(text)
        try:
            item = int(text)
        except ValueError:
            raise ValueError(
                f"{context}: unknown component {text!r}; give its index 0–{ACTION_SIZE - 1} or "
                f"one of {names}"
            ) from None
    elif not isinstance(item, (int, np.integer)) or isinstance(item, bool):
        raise ValueError(f"{context}: {item!r} is neither a name nor an index")
    if not 0 <= item < ACTION_SIZE:
        raise ValueError(f"{context}: component {item} is not in 0–{ACTION_SIZE - 1}")
    return int(item)


def resolve_components(spec: Sequence[int | str] | None) -> tuple[int, ...] | None:
    """The component indices of ``spec`` (indices 0–21 or names such as ``internal_force.x``),
    sorted; None for None (all 22).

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
    indices = [component_index(item, "action_components") for item in spec]
    if len(set(indices)) != len(indices):
        raise ValueError(f"action_components names a component twice: {list(spec)}")
    return tuple(sorted(indices))


def parse_assignment(
    text: str, n_agents: int | None, context: str = "--action"
) -> tuple[list[int] | None, int, float]:
    """``AGENT:COMPONENT=VALUE`` → (agents, component index, value). ``AGENT`` is an index or
    ``*`` (every agent: None when ``n_agents`` is None, the agents not known yet); ``VALUE`` a
    unit action in [−1, 1].

    Raises:
        ValueError: the text is malformed, the agent (when ``n_agents`` is given) or component
            does not exist, or the value is not a number in [−1, 1].
    """
    if not isinstance(text, str):
        raise ValueError(f"{context} takes AGENT:COMPONENT=VALUE strings, got {text!r}")
    head, sep, value_text = text.partition("=")
    agent_text, colon, component_text = head.partition(":")
    if not sep or not colon:
        raise ValueError(
            f"{context} takes AGENT:COMPONENT=VALUE (e.g. 0:internal_force.x=-0.5 or "
            f"*:force_gain=1), got {text!r}"
        )
    if agent_text.strip() == "*":
        agents = None if n_agents is None else list(range(n_agents))
    else:
        try:
            agent = int(agent_text)
        except ValueError:
            raise ValueError(f"{context} {text!r}: the agent must be an index or *") from None
        if agent < 0:
            raise ValueError(f"{context} {text!r}: the agent index must be ≥ 0, got {agent}")
        if n_agents is not None and agent >= n_agents:
            raise ValueError(
                f"{context} {text!r}: agent {agent} does not exist; there are {n_agents} "
                f"(0–{n_agents - 1})"
            )
        agents = [agent]
    component = component_index(component_text, f"{context} {text!r}")
    try:
        value = float(value_text)
    except ValueError:
        raise ValueError(f"{context} {text!r}: the value must be a number") from None
    if not -1.0 <= value <= 1.0:
        raise ValueError(
            f"{context} {text!r}: the value is a unit action and must lie in [-1, 1], got "
            f"{value} (the environment's *_bound keyword arguments set the physical scale)"
        )
    return agents, component, value


def resolve_prior(
    spec: Sequence[str] | None, n_agents: int | None, context: str = "action_prior"
) -> np.ndarray | None:
    """The (n_agents, 22) residual of ``spec``, a list of ``AGENT:COMPONENT=VALUE`` (the YAML's
    ``action_prior``, or ``training.constant``'s ``--action`` with ``context="--action"``;
    later entries overwrite earlier ones); None for None or an empty list. With ``n_agents``
    None the entries are only checked.

    Raises:
        ValueError: not a list, or an entry :func:`parse_assignment` refuses.
    """
    if spec is None:
        return None
    if isinstance(spec, (str, bytes)) or not isinstance(spec, Sequence):
        raise ValueError(
            f"{context} must be a list of AGENT:COMPONENT=VALUE strings (or null), got {spec!r}"
        )
    parsed = [parse_assignment(text, n_agents, context) for text in spec]
    if n_agents is None or not parsed:
        return None
    prior = np.zeros((n_agents, ACTION_SIZE))
    for agents, component, value in parsed:
        prior[agents, component] = value
    return prior


def expand_actions(
    actions: np.ndarray, components: tuple[int, ...] | None, prior: np.ndarray | None = None
) -> np.ndarray:
    """The policy's (n, k) actions on ``components`` (None: all 22) → the environment's (n, 22),
    zero outside the components; plus ``prior`` ((m, 22), row s gets ``prior[s % m]``, so
    slot ``j·m + i`` of a batch of teams gets agent i's prior) and clipped to [−1, 1] when a
    prior is given."""
    actions = np.asarray(actions)
    width = ACTION_SIZE if components is None else len(components)
    if actions.ndim != 2 or actions.shape[1] != width:
        which = "all components" if components is None else f"components {list(components)}"
        raise ValueError(f"expected (n, {width}) actions for {which}, got {actions.shape}")
    # with a prior, in its precision (a float32 policy output must not round the prior)
    dtype = actions.dtype if prior is None else np.result_type(actions.dtype, prior.dtype)
    if components is None:
        full = actions if prior is None else actions.astype(dtype)
    else:
        full = np.zeros((actions.shape[0], ACTION_SIZE), dtype=dtype)
        full[:, components] = actions
    if prior is None:
        return full
    m = prior.shape[0]
    if actions.shape[0] % m:
        raise ValueError(
            f"{actions.shape[0]} action rows are not whole teams of the prior's {m} agents"
        )
    full += np.tile(prior, (actions.shape[0] // m, 1))
    return np.clip(full, -1.0, 1.0, out=full)
