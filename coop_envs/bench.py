"""Speed of the carrying environment: ``python -m coop_envs.bench``.

::

    python -m coop_envs.bench [--robots 2 4] [--teams 1 8 32] [--threads 1]
        [--steps 100] [--decision-period 0.02] [--seed 0] [--json PATH]
        [--against REF [--repeats 3]]

For each team size n and batch size B it steps a :class:`~coop_envs.envs.batch.CarryBatch`
of B teams (what every front end steps; ``--threads`` advance the physics) for ``--steps``
zero-action decision steps (the analytic baseline; one untimed step first, in which the
controllers start; an episode that ends is reset, the reset not timed) and prints

* env steps per second (one team's decision step is one env step, so B of them per batch step),
  of wall time and of the process's CPU time (the per-core figure when threads are used), and
  the real-time factor (simulated seconds of all teams per wall second);
* the ratio of one env step's cost to the bare MuJoCo substeps it contains, the bare cost
  measured in the same run: as many ``mj_step`` calls of one team from the reset state, servos
  holding the keyframe posture, with nothing else;
* the team controller's cost per robot per control period [µs];
* the cost of one simulated humanoid-second against Gymnasium's ``Humanoid-v5`` measured in the
  same run (zero actions; skipped with a note when Gymnasium's MuJoCo environments do not
  import, e.g. without ``imageio``);
* the per-component profile of the step, as shares of the step and as µs per robot per
  control period (so that a phase amortised across the batch shows as a smaller figure at a
  larger B; ``--teams 1 8 32`` gives the table the speed work is judged by): physics
  (``mj_step`` and the sensor read-out of each substep), the controller (split into the
  walking controllers' estimation, footstep planner, preview control, IK, inverse dynamics,
  balance feedback, and the rest: the team law), the metrics, the observation and the reward;
  ``other`` is the batch's own share (with threads, shares of CPU time).

``--against REF`` measures a git commit of this repository side by side with the working tree,
in one run: REF is exported (``git archive``) into a temporary folder, and both versions run
this benchmark in fresh subprocesses, alternating, ``--repeats`` times, for every ``--robots``
and ``--teams`` (B > 1 needs a REF that has ``--teams``); the table gives each side's median
env steps/s, the median of the per-repeat ratios and each repeat's ratio, and the median ratio
of env steps per CPU-second (less moved by other processes on the machine than wall time). On a
shared, noisy machine only such ratios are comparable.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tarfile
import tempfile
import time
from pathlib import Path

import gymnasium
import mujoco
import numpy as np

from coop_envs.envs.batch import CarryBatch
from coop_envs.envs.config import ACTION_SIZE, EnvConfig
from coop_envs.envs.core import CoreProfile

__all__ = ["against", "benchmark", "humanoid_v5_cost", "main"]

_WALKING = ("estimation", "planner", "preview", "ik", "dynamics", "feedback")


def _profile_state(profile: CoreProfile) -> tuple:
    return dict(profile.totals), profile.periods, profile.substeps


def _restore_profile(profile: CoreProfile, state: tuple) -> None:
    totals, profile.periods, profile.substeps = state
    profile.totals = dict(totals)


def _bare_substeps(core, count: int, seed: int, least: int = 2000) -> float:
    """Wall time [s] of ``count`` bare ``mj_step`` of one team from a fresh reset (measured
    over at least ``least`` steps, from as many resets as that takes, and scaled to ``count``:
    a short sample is too noisy to divide by)."""
    model = core.model
    total = max(count, least)
    per_reset = max(count, 1)
    wall = 0.0
    done = 0
    while done < total:
        core.reset(np.random.default_rng(seed))
        data = core.data
        steps = min(per_reset, total - done)
        t0 = time.perf_counter()
        for _ in range(steps):
            mujoco.mj_step(model, data)
        wall += time.perf_counter() - t0
        done += steps
    return wall * count / total


def humanoid_v5_cost(steps: int = 1000, seed: int = 0) -> float | None:
    """Wall time [s] per simulated second of Gymnasium's ``Humanoid-v5`` (zero actions, resets
    not timed), or None when Gymnasium's MuJoCo environments cannot be imported."""
    try:
        env = gymnasium.make("Humanoid-v5")
    except (ImportError, gymnasium.error.Error):
        return None
    env.reset(seed=seed)
    zero = np.zeros(env.action_space.shape)
    wall = 0.0
    for _ in range(steps):
        t0 = time.perf_counter()
        _, _, terminated, truncated, _ = env.step(zero)
        wall += time.perf_counter() - t0
        if terminated or truncated:
            env.reset()
    dt = env.unwrapped.dt
    env.close()
    return wall / (steps * dt)


def benchmark(
    n_robots: int,
    steps: int,
    decision_period: float = 0.02,
    seed: int = 0,
    teams: int = 1,
    threads: int = 1,
) -> dict:
    """Time ``steps`` zero-action decision steps of a batch of ``teams`` teams of ``n_robots``
    humanoids (module docstring), after one untimed step in which the controllers start; a
    team whose episode ends is reset (not timed)."""
    if steps < 1:
        raise ValueError(f"steps must be ≥ 1, got {steps}")
    batch = CarryBatch(
        EnvConfig(n_robots=n_robots, decision_period=decision_period, max_cycles=steps + 1),
        teams,
        threads=threads,
    )
    batch.reset(seeds=[seed + b for b in range(teams)])
    zero = np.zeros((teams, n_robots, ACTION_SIZE))
    batch.step(zero)  # not timed: the controllers start (preview gains, initial IK)
    for core in batch.cores:
        core.profile.clear()
    wall = cpu = 0.0
    episodes = teams
    for _ in range(steps):
        t0, c0 = time.perf_counter(), time.process_time()
        out = batch.step(zero)
        wall += time.perf_counter() - t0
        cpu += time.process_time() - c0
        ended = np.flatnonzero(out.terminated | out.truncated).tolist()
        if ended:  # the reset's settle periods stay out of the profile, as out of the time
            kept = [_profile_state(batch.cores[b].profile) for b in ended]
            batch.reset(ended, [seed + episodes + j for j in range(len(ended))])
            for b, state in zip(ended, kept, strict=True):
                _restore_profile(batch.cores[b].profile, state)
            episodes += len(ended)
    totals = dict.fromkeys(CoreProfile.COMPONENTS, 0.0)
    substeps = periods = 0
    for core in batch.cores:
        for k, v in core.profile.totals.items():
            totals[k] += v
        substeps += core.profile.substeps
        periods += core.profile.periods
    batch.close()
    team_steps = steps * teams
    sim_time = substeps * batch.config.timestep  # summed over the teams
    bare = _bare_substeps(batch.cores[0], substeps // teams, seed) * teams
    walking = sum(totals[k] for k in _WALKING)
    components = {
        "physics": totals["physics"],
        **{f"controller.{k}": totals[k] for k in _WALKING},
        "controller.team_and_rest": totals["controller"] - walking,
        "metrics": totals["metrics"],
        "observation": totals["observation"],
        "reward": totals["reward"],
    }
    basis = cpu if threads > 1 else wall  # with threads the components add up to CPU time
    components["other"] = basis - sum(components.values())
    return {
        "robots": n_robots,
        "teams": teams,
        "threads": threads,
        "steps": steps,
        "episodes": episodes,
        "decision_period_s": decision_period,
        "substeps": substeps,
        "control_periods": periods,
        "sim_s": sim_time,
        "wall_s": wall,
        "cpu_s": cpu,
        "steps_per_s": team_steps / wall,
        "steps_per_cpu_s": team_steps / cpu,
        "real_time_factor": sim_time / wall,
        "bare_substeps_wall_s": bare,
        "bare_real_time_factor": sim_time / bare,
        "step_to_bare_ratio": wall / bare,
        "controller_us_per_robot_period": 1e6 * totals["controller"] / (periods * n_robots),
        "wall_s_per_humanoid_s": wall / (sim_time * n_robots),
        "profile_s": components,
        "profile_fraction": {k: v / basis for k, v in components.items()},
        "profile_us_per_robot_period": {
            k: 1e6 * v / (periods * n_robots) for k, v in components.items()
        },
    }


def _table(results: list[dict], humanoid: float | None) -> str:
    lines = [
        "| robots | teams B | threads | env steps/s | per CPU-s | real-time factor | "
        "step / bare substeps | bare MuJoCo RTF | controller µs / robot / period | "
        "humanoid-s cost / Humanoid-v5 |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in results:
        versus = "n/a" if humanoid is None else f"{r['wall_s_per_humanoid_s'] / humanoid:.1f}"
        lines.append(
            f"| {r['robots']} | {r['teams']} | {r['threads']} | {r['steps_per_s']:.1f} | "
            f"{r['steps_per_cpu_s']:.1f} | {r['real_time_factor']:.2f} | "
            f"{r['step_to_bare_ratio']:.1f} | {r['bare_real_time_factor']:.1f} | "
            f"{r['controller_us_per_robot_period']:.0f} | {versus} |"
        )
    lines += _profile_table(
        results, "component", " [%]", "profile_fraction", lambda v: f"{100 * v:.1f}"
    )
    lines += _profile_table(
        results,
        "phase [µs per robot per control period]",
        "",
        "profile_us_per_robot_period",
        lambda v: f"{v:.0f}",
    )
    total = " | ".join(f"{sum(r['profile_us_per_robot_period'].values()):.0f}" for r in results)
    lines.append(f"| all | {total} |")
    return "\n".join(lines)


def _profile_table(results: list[dict], title: str, unit: str, key: str, cell) -> list[str]:
    """A blank line and one table of ``r[key]`` per component, a column per result, each value
    written by ``cell``."""
    lines = [
        "",
        f"| {title} | "
        + " | ".join(f"{r['robots']} robots, B={r['teams']}{unit}" for r in results)
        + " |",
        "|---|" + "---|" * len(results),
    ]
    for name in results[0][key]:
        lines.append(f"| {name} | " + " | ".join(cell(r[key][name]) for r in results) + " |")
    return lines


def _export(ref: str, folder: Path) -> Path:
    """``git archive`` of commit ``ref`` of this repository, unpacked into ``folder``."""
    root = Path(__file__).resolve().parents[1]
    archive = folder / "ref.tar"
    try:
        subprocess.run(
            ["git", "-C", str(root), "archive", "--format=tar", "-o", str(archive), ref],
            check=True,
            capture_output=True,
            text=True,
        )
    except subprocess.CalledProcessError as error:
        raise SystemExit(
            f"--against {ref!r}: git archive failed in {root}: {error.stderr.strip()}"
        ) from None
    tree = folder / "ref"
    with tarfile.open(archive) as tar:
        tar.extractall(tree, filter="data")
    return tree


def _run_side(
    tree: Path, robots: list[int], steps: int, seed: int, out: Path, teams: list[int]
) -> list[dict]:
    """This benchmark of the package in ``tree``, in a fresh interpreter."""
    env = {**os.environ, "PYTHONPATH": str(tree)}
    command = [sys.executable, "-m", "coop_envs.bench", "--steps", str(steps), "--seed", str(seed)]
    command += ["--robots", *map(str, robots), "--json", str(out)]
    if teams != [1]:  # commits before the batch had no --teams
        command += ["--teams", *map(str, teams)]
    done = subprocess.run(command, cwd=tree, env=env, capture_output=True, text=True)
    if done.returncode != 0:
        raise SystemExit(f"benchmark of {tree} failed:\n{done.stderr[-2000:]}")
    return json.loads(out.read_text())


def against(
    ref: str,
    robots: list[int],
    steps: int,
    seed: int = 0,
    repeats: int = 3,
    teams: list[int] | None = None,
) -> dict:
    """Env steps/s of commit ``ref`` and of the working tree, alternating (module docstring),
    for each team size n and batch size B (``teams``, default [1]); the rows are keyed
    ``"n"`` for B = 1 and ``"n×B"`` otherwise."""
    teams = [1] if teams is None else list(teams)
    here = Path(__file__).resolve().parents[1]
    keys = {(n, b): str(n) if b == 1 else f"{n}×{b}" for n in robots for b in teams}
    rows: dict[str, dict[str, list[float]]] = {
        k: {"ref": [], "new": [], "ref_cpu": [], "new_cpu": []} for k in keys.values()
    }
    with tempfile.TemporaryDirectory(prefix="coop-envs-bench-") as tmp:
        folder = Path(tmp)
        tree = _export(ref, folder)
        for _ in range(repeats):
            for side, path in (("ref", tree), ("new", here)):
                out = folder / f"{side}.json"
                for result in _run_side(path, robots, steps, seed, out, teams):
                    key = keys[(result["robots"], result.get("teams", 1))]
                    rows[key][side].append(result["steps_per_s"])
                    rows[key][f"{side}_cpu"].append(result["steps_per_cpu_s"])
    return {
        "ref": ref,
        "repeats": repeats,
        "steps": steps,
        "robots": {
            key: {
                "ref_steps_per_s": v["ref"],
                "new_steps_per_s": v["new"],
                "ratio_median": statistics.median(
                    b / a for a, b in zip(v["ref"], v["new"], strict=True)
                ),
                "ref_steps_per_cpu_s": v["ref_cpu"],
                "new_steps_per_cpu_s": v["new_cpu"],
                "cpu_ratio_median": statistics.median(
                    b / a for a, b in zip(v["ref_cpu"], v["new_cpu"], strict=True)
                ),
            }
            for key, v in rows.items()
        },
    }


def _against_table(result: dict) -> str:
    lines = [
        f"against {result['ref']} ({result['repeats']} alternating repeats of "
        f"{result['steps']} steps)",
        "",
        "| robots (× teams B) | ref steps/s (median) | this tree steps/s (median) | "
        "ratio (median) | ratio per repeat | CPU-time ratio (median) |",
        "|---|---|---|---|---|---|",
    ]
    for n, r in result["robots"].items():
        ratios = " / ".join(
            f"{b / a:.2f}" for a, b in zip(r["ref_steps_per_s"], r["new_steps_per_s"], strict=True)
        )
        lines.append(
            f"| {n} | {statistics.median(r['ref_steps_per_s']):.1f} | "
            f"{statistics.median(r['new_steps_per_s']):.1f} | {r['ratio_median']:.2f} | "
            f"{ratios} | {r['cpu_ratio_median']:.2f} |"
        )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m coop_envs.bench", description=__doc__.split("\n\n")[0]
    )
    parser.add_argument("--robots", type=int, nargs="+", choices=(2, 4), default=[2, 4])
    parser.add_argument("--steps", type=int, default=100, help="env steps per team size")
    parser.add_argument(
        "--teams", type=int, nargs="+", default=[1], help="batch sizes B (teams per process)"
    )
    parser.add_argument(
        "--threads", type=int, default=1, help="threads that advance the teams' physics"
    )
    parser.add_argument("--decision-period", type=float, default=0.02, help="[s]")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--json", metavar="PATH", help="also write the figures as JSON")
    parser.add_argument("--against", metavar="REF", help="a git commit to measure side by side")
    parser.add_argument("--repeats", type=int, default=3, help="alternations with --against")
    args = parser.parse_args(argv)
    if args.steps < 1:
        parser.error(f"--steps must be ≥ 1, got {args.steps}")
    if args.repeats < 1:
        parser.error(f"--repeats must be ≥ 1, got {args.repeats}")
    if min(args.teams) < 1 or args.threads < 1:
        parser.error(f"--teams and --threads must be ≥ 1, got {args.teams} and {args.threads}")
    if args.against:
        result = against(args.against, args.robots, args.steps, args.seed, args.repeats, args.teams)
        print(_against_table(result))
    else:
        result = [
            benchmark(n, args.steps, args.decision_period, args.seed, b, args.threads)
            for n in args.robots
            for b in args.teams
        ]
        humanoid = humanoid_v5_cost(seed=args.seed)
        print(_table(result, humanoid))
        if humanoid is None:
            print("\nHumanoid-v5 not measured: Gymnasium's MuJoCo environments do not import here")
        print(
            '\ntargets (docs/design.md, "Speed"): at B = 32, step / bare substeps ≤ 2 and a '
            "humanoid-second ≤ 3× Humanoid-v5's, two and four humanoids; a phase amortised by "
            "the batch shows as fewer µs per robot-period at larger B"
        )
    if args.json:
        Path(args.json).write_text(json.dumps(result, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
