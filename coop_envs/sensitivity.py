"""Does each action component act on the team within a step cycle? ``python -m
coop_envs.sensitivity``.

::

    python -m coop_envs.sensitivity [--robots 2] [--states 4] [--start 2.0] [--spacing 0.2]
        [--horizon 0.8] [--hold SECONDS] [--agent 0] [--seed 0] [--set KEY=VALUE ...]
        [--json PATH]

From ``--states`` states of one zero-action episode of ``carry_v1`` (the first ``--start`` s
after the settle, then every ``--spacing`` s, so that they sample the gait's phases), each
action component of agent ``--agent`` is set to +1 and to −1 for one decision period (or
held for ``--hold`` s, at most the horizon), then the action is zero again. Over the next
``--horizon`` s from the pulse's start (one step cycle: 0.8 s), each rollout is compared with
the zero-action rollout from the same state (snapshots, :meth:`CarryParallelEnv.snapshot`):

* ``dF_AB``: the change of the peak of ‖f^I − f^I,des‖ on the label between the first two
  robots (F^I_AB, where the touch-down spikes are) [N];
* ``dF_team``: the same for the team's largest label [N];
* ``dmargin``: the change of the team's minimum ZMP margin [mm];
* ``derror``: the change of the maximum object position error [mm].

Every figure is measured from every control period (period hooks), with the metrics' own
definitions (ground truth, docs/design.md "Metrics"). The table gives, per component and
sign, the mean over the states of each change, and the largest |change| over the states;
``acts`` says whether any of the four moved by more than :data:`ACTS_THRESHOLDS`.
``--set KEY=VALUE`` passes environment keyword arguments (values parsed as JSON, e.g.
``--set hand_rotation_bound=0``).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from typing import NamedTuple

import numpy as np

from coop_envs.envs.batch import ACTION_STRUCTURE
from coop_envs.envs.config import ACTION_SIZE
from coop_envs.envs.parallel_env import CarryParallelEnv

__all__ = ["ACTS_THRESHOLDS", "Effect", "component_names", "main", "sensitivity"]

ACTS_THRESHOLDS = {"dF_AB": 0.5, "dF_team": 0.5, "dmargin": 0.1, "derror": 0.1}
"""The smallest change [N, N, mm, mm] that counts as the component acting."""


class Effect(NamedTuple):
    """The changes one component's pulse caused, per state (arrays of shape (states,))."""

    component: int
    sign: float
    dF_AB: np.ndarray  # [N]
    dF_team: np.ndarray  # [N]
    dmargin: np.ndarray  # [mm]
    derror: np.ndarray  # [mm]

    def acts(self) -> bool:
        return any(float(np.max(np.abs(getattr(self, k)))) > v for k, v in ACTS_THRESHOLDS.items())


def component_names() -> list[str]:
    """The 21 action components' names, e.g. ``right_hand_position.x``."""
    names = [""] * ACTION_SIZE
    axes = {3: "xyz", 2: "xy", 1: ("",)}
    for block, rows in ACTION_STRUCTURE.items():
        size = rows.stop - rows.start
        for k, axis in zip(range(rows.start, rows.stop), axes[size], strict=True):
            names[k] = f"{block}.{axis}" if axis else block
    return names


class _Recorder:
    """Per control period: the force error of every label, the margins, the object error."""

    def __init__(self) -> None:
        self.rows: list[tuple[np.ndarray, np.ndarray, float]] = []

    def __call__(self, core, record) -> None:
        if record.unstable is not None:
            self.rows.append((np.full(core.n_internal // 6, np.inf), record.margins, np.inf))
            return
        force = np.linalg.norm(record.internal_error.reshape(-1, 6)[:, :3], axis=1)
        error = float(np.linalg.norm(core.data.xpos[core.object_body] - record.object_reference))
        self.rows.append((force, record.margins.copy(), error))

    def summary(self, label_ab: int) -> np.ndarray:
        force = np.stack([r[0] for r in self.rows])
        margins = np.stack([r[1] for r in self.rows])
        errors = np.array([r[2] for r in self.rows])
        margin = np.nanmin(margins) if np.any(np.isfinite(margins)) else np.nan
        return np.array([force[:, label_ab].max(), force.max(), margin, errors.max()])


def sensitivity(
    n_robots: int = 2,
    states: int = 4,
    start: float = 2.0,
    spacing: float = 0.2,
    horizon: float = 0.8,
    agent: int = 0,
    seed: int = 0,
    components=None,
    env_kwargs: dict | None = None,
    hold: float | None = None,
) -> list[Effect]:
    """The pulse responses of the module docstring, one :class:`Effect` per component and
    sign (``components``: indices, default all 22; ``hold``: how long the pulse lasts [s],
    default one decision period, rounded to whole decisions)."""
    components = range(ACTION_SIZE) if components is None else components
    kwargs = {"n_robots": n_robots, **(env_kwargs or {})}
    decision = CarryParallelEnv(**kwargs).config.decision_period
    decisions = max(1, round(horizon / decision))
    held = 1 if hold is None else max(1, round(hold / decision))
    if held > decisions:
        raise ValueError(
            f"hold ({hold} s, {held} decisions) must not exceed the horizon ({horizon} s, "
            f"{decisions} decisions)"
        )
    span = start + (states - 1) * spacing + horizon
    kwargs.setdefault("max_cycles", round(span / decision) + 2)
    env = CarryParallelEnv(**kwargs)
    if not 0 <= agent < n_robots:
        raise ValueError(f"agent must be in 0…{n_robots - 1}, got {agent}")
    recorder = _Recorder()
    env.core.add_period_hook(recorder)
    label_ab = env.core.basis.index("AB")
    env.reset(seed=seed)
    zero = {a: np.zeros(ACTION_SIZE, dtype=np.float32) for a in env.possible_agents}
    snapshots = []
    steps = 0
    for k in range(states):
        target = round((start + k * spacing) / decision)
        while steps < target:
            env.step(zero)
            steps += 1
        snapshots.append(env.snapshot())

    def rollout(snapshot, first: dict) -> np.ndarray:
        env.restore(snapshot)
        recorder.rows.clear()
        env.step(first)
        for j in range(1, decisions):
            if not env.agents:
                break
            env.step(first if j < held else zero)
        return recorder.summary(label_ab)

    baselines = [rollout(s, zero) for s in snapshots]
    effects = []
    name = env.possible_agents[agent]
    for c in components:
        for sign in (1.0, -1.0):
            pulse = dict(zero)
            pulse[name] = np.zeros(ACTION_SIZE, dtype=np.float32)
            pulse[name][c] = sign
            deltas = np.array(
                [rollout(s, pulse) - b for s, b in zip(snapshots, baselines, strict=True)]
            )
            effects.append(
                Effect(
                    int(c),
                    sign,
                    deltas[:, 0],
                    deltas[:, 1],
                    1e3 * deltas[:, 2],
                    1e3 * deltas[:, 3],
                )
            )
    env.close()
    return effects


def markdown_table(effects: list[Effect]) -> str:
    """Per component and sign: mean change over the states (largest |change| in brackets)."""
    names = component_names()
    lines = [
        "| index | component | sign | ΔF^I_AB peak [N] | ΔF^I team peak [N] | Δ min ZMP margin "
        "[mm] | Δ max object error [mm] | acts |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for e in effects:
        cells = [
            f"{np.mean(v):+.2f} ({np.max(np.abs(v)):.2f})"
            for v in (e.dF_AB, e.dF_team, e.dmargin, e.derror)
        ]
        sign = "+1" if e.sign > 0 else "−1"
        acts = "yes" if e.acts() else "**no**"
        lines.append(
            f"| {e.component} | {names[e.component]} | {sign} | {' | '.join(cells)} | {acts} |"
        )
    return "\n".join(lines)


def _parse_set(items: list[str]) -> dict:
    out = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key:
            raise SystemExit(
                f"--set takes KEY=VALUE (an environment keyword argument), got {item!r}"
            )
        try:
            out[key] = json.loads(value)
        except json.JSONDecodeError:
            out[key] = value
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m coop_envs.sensitivity", description=__doc__.split("\n\n")[0]
    )
    parser.add_argument("--robots", type=int, default=2, choices=(2, 4))
    parser.add_argument("--states", type=int, default=4)
    parser.add_argument(
        "--start", type=float, default=2.0, help="first state, after the settle [s]"
    )
    parser.add_argument("--spacing", type=float, default=0.2, help="between the states [s]")
    parser.add_argument("--horizon", type=float, default=0.8, help="measured after a pulse [s]")
    parser.add_argument(
        "--hold", type=float, help="how long each pulse lasts [s] (default: one decision)"
    )
    parser.add_argument("--agent", type=int, default=0)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    parser.add_argument("--json", metavar="PATH", help="also write the effects as JSON")
    args = parser.parse_args(argv)
    if args.states < 1 or args.horizon <= 0 or args.spacing <= 0 or args.start < 0:
        parser.error("--states must be ≥ 1, --horizon and --spacing > 0, --start ≥ 0")
    if args.hold is not None and not 0 < args.hold <= args.horizon:
        parser.error(f"--hold must lie in (0, --horizon = {args.horizon}] s, got {args.hold}")
    t0 = time.perf_counter()
    effects = sensitivity(
        args.robots,
        args.states,
        args.start,
        args.spacing,
        args.horizon,
        args.agent,
        args.seed,
        env_kwargs=_parse_set(args.set),
        hold=args.hold,
    )
    print(markdown_table(effects))
    dead = sorted({e.component for e in effects} - {e.component for e in effects if e.acts()})
    print(
        f"\ncomponents that act on neither sign: {dead or 'none'} "
        f"({time.perf_counter() - t0:.0f} s)"
    )
    if args.json:
        rows = [
            {"component": e.component, "sign": e.sign, "acts": e.acts(),
             **{k: getattr(e, k).tolist() for k in ("dF_AB", "dF_team", "dmargin", "derror")}}
            for e in effects
        ]  # fmt: skip
        with open(args.json, "w") as f:
            json.dump({"arguments": vars(args), "effects": rows}, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
