"""Long random-action runs of the carrying environment: ``python -m coop_envs.soak``.

::

    python -m coop_envs.soak [--steps 100000] [--robots 2 4] [--hand-scales 1 40]
        [--teams 32] [--max-cycles 50] [--seed 0] [--json PATH] [--progress-every 5000]

For each team size and each hand-bound scale, ``--steps`` env steps (one team's decision step
each) of ``carry_v1``'s batch of teams (:class:`~coop_envs.envs.batch.CarryBatch`, ``--teams``
of them, what ``make_vec`` and the SB3 adapter step) with seeded uniform random actions in
[−1, 1]; a team whose episode ends is reset with the next seed. A scale k
multiplies the default hand-residual bounds (:class:`~coop_envs.envs.config.EnvConfig`
``hand_position_bound``, ``hand_rotation_bound``) by k: at 40 the hands are thrown against the
stiff grasp, which provokes grasp overloads, falls and unstable simulations, the episode ends
the environment must detect and report.

It counts, and the run passes only when the first three are zero:

* exceptions raised by ``reset`` or ``step`` (the first few are kept, with their message);
* non-finite observations or rewards handed to the agents;
* episode ends without a reason: a termination whose ``infos[agent]["termination_reason"]``
  is None (a truncation at ``max_cycles`` is an end with reason ``"truncated"``);

and it reports the episode ends by reason and the resident memory (RSS): its growth from the
10th reset after the teams' first ones (``teams + 10``) to the last must stay within 50 MB
when there are at least 1 000 resets.

Every ``--progress-every`` env steps (0: never) a line on stderr gives the counts so far, the
RSS, the rate and the time left at that rate, so that a run stopped before its end (a session's
limit) still says what it saw and how far it got.

A benchmark, not a unit test: with the defaults it runs for about an hour per team size on one
core, and four humanoids at hand scale 40 (more resets) for more than two.
``tests/test_soak.py`` runs it with a tiny budget.
"""

from __future__ import annotations

import argparse
import json
import math
import resource
import sys
import time
from collections import Counter
from pathlib import Path

import numpy as np

from coop_envs.envs.batch import CarryBatch
from coop_envs.envs.config import ACTION_SIZE, EnvConfig

__all__ = ["RSS_LIMIT_MB", "main", "resident_mb", "soak"]

RSS_LIMIT_MB = 50.0
"""Allowed RSS growth from the 10th reset after the teams' first ones to the last [MB], with at
least 1 000 resets."""
_BASELINE_RESET = 10
_KEPT_ERRORS = 5


def resident_mb() -> float:
    """The process's resident memory now [MB] (``/proc/self/statm``; the peak from
    ``getrusage`` where ``/proc`` is missing)."""
    try:
        pages = int(Path("/proc/self/statm").read_text().split()[1])
    except (OSError, IndexError, ValueError):
        return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    return pages * resource.getpagesize() / 2**20


def _scaled_hand_bounds(scale: float) -> dict:
    defaults = EnvConfig()
    return {
        "hand_position_bound": tuple(float(scale * b) for b in defaults.hand_position_bound),
        "hand_rotation_bound": float(scale * defaults.hand_rotation_bound),
    }


def soak(
    n_robots: int,
    steps: int,
    hand_scale: float = 1.0,
    max_cycles: int = 50,
    seed: int = 0,
    teams: int = 32,
    progress_every: int = 0,
    stream=None,
):
    """Run ``steps`` random-action env steps (module docstring) on a batch of ``teams`` teams
    and return the counts as a dict. One env step is one team's decision step; each team whose
    episode ends is reset with the next seed, the others go on. With ``progress_every`` > 0, a
    progress line is written to ``stream`` (default stderr) each time that many more env steps
    are done."""
    if steps < 1 or max_cycles < 1 or teams < 1:
        raise ValueError(
            f"steps, max_cycles and teams must be ≥ 1, got {steps}, {max_cycles} and {teams}"
        )
    if not (isinstance(progress_every, int) and progress_every >= 0):
        raise ValueError(f"progress_every must be an integer ≥ 0, got {progress_every!r}")
    stream = sys.stderr if stream is None else stream
    if not (math.isfinite(hand_scale) and hand_scale > 0):
        raise ValueError(f"hand_scale must be a positive number, got {hand_scale}")
    config = EnvConfig(n_robots=n_robots, max_cycles=max_cycles, **_scaled_hand_bounds(hand_scale))
    batch = CarryBatch(config, teams)
    rng = np.random.default_rng(seed)
    reasons: Counter[str] = Counter()
    errors: list[str] = []
    counts = {"exceptions": 0, "nonfinite_observations": 0, "nonfinite_rewards": 0}
    counts["ends_without_reason"] = 0
    rss: list[float] = []
    resets = 0
    next_seed = seed
    episode_seeds = np.full(teams, -1)
    live = np.zeros(teams, dtype=bool)
    wall0 = time.perf_counter()

    def reset(which) -> None:
        nonlocal resets, next_seed
        for b in which:  # one by one: a failing reset is counted and the next seed tried
            episode_seeds[b] = next_seed
            next_seed += 1
            try:
                observations = batch.reset([b], [int(episode_seeds[b])])
            except Exception as error:  # a soak counts every failure instead of stopping
                counts["exceptions"] += 1
                if len(errors) < _KEPT_ERRORS:
                    errors.append(
                        f"reset(seed={episode_seeds[b]}): {type(error).__name__}: {error}"
                    )
                live[b] = False
                continue
            live[b] = True
            resets += 1
            rss.append(resident_mb())
            if not np.all(np.isfinite(observations)):
                counts["nonfinite_observations"] += 1

    def report() -> None:
        elapsed = time.perf_counter() - wall0
        rate = done / elapsed if elapsed > 0 else float("nan")
        ends = ", ".join(f"{k} {v}" for k, v in sorted(reasons.items())) or "none"
        print(
            f"soak {n_robots} robots, scale {hand_scale:g}: {done}/{steps} env steps, "
            f"{resets} resets, exceptions {counts['exceptions']}, non-finite obs/rewards "
            f"{counts['nonfinite_observations']}/{counts['nonfinite_rewards']}, ends without "
            f"reason {counts['ends_without_reason']}, ends: {ends}; RSS "
            f"{rss[-1] if rss else float('nan'):.1f} MB; {elapsed:.0f} s, {rate:.1f} env steps/s, "
            f"≈ {(steps - done) / rate if rate > 0 else float('nan'):.0f} s left",
            file=stream,
            flush=True,
        )

    reset(range(teams))
    done = 0
    next_report = progress_every
    while done < steps:
        if progress_every and done >= next_report:
            report()
            next_report = (done // progress_every + 1) * progress_every
        if not live.any():
            reset(np.flatnonzero(~live))
            continue
        stepped = np.flatnonzero(live)[: steps - done]
        actions = rng.uniform(-1.0, 1.0, (len(stepped), n_robots, ACTION_SIZE))
        try:
            out = batch.step(actions, teams=stepped)
        except Exception as error:
            counts["exceptions"] += 1
            if len(errors) < _KEPT_ERRORS:
                seeds = episode_seeds[stepped].tolist()
                errors.append(f"step (episode seeds {seeds}): {type(error).__name__}: {error}")
            reset(stepped)  # their states are unknown after an exception
            done += len(stepped)
            continue
        done += len(stepped)
        counts["nonfinite_observations"] += int(
            (~np.isfinite(out.observations).all(axis=(1, 2))).sum()
        )
        counts["nonfinite_rewards"] += int((~np.isfinite(out.rewards).all(axis=1)).sum())
        ended = []
        for q, b in enumerate(stepped.tolist()):
            if out.terminated[q]:
                reasons[_reason_class(out.reasons[q])] += 1
                counts["ends_without_reason"] += out.reasons[q] is None
                ended.append(b)
            elif out.truncated[q]:
                reasons["truncated"] += 1
                ended.append(b)
        reset(ended)
    wall = time.perf_counter() - wall0
    batch.close()
    # the baseline after every team's first episode (the teams' first resets come before any
    # step, so the warm-up of their controllers would count as growth)
    baseline = min(teams + _BASELINE_RESET, len(rss)) - 1
    growth = rss[-1] - rss[baseline] if rss else 0.0
    checked = resets >= 1000
    passed = (
        counts["exceptions"] == 0
        and counts["nonfinite_observations"] == 0
        and counts["nonfinite_rewards"] == 0
        and counts["ends_without_reason"] == 0
        and (not checked or growth <= RSS_LIMIT_MB)
    )
    return {
        "robots": n_robots,
        "hand_scale": hand_scale,
        "steps": steps,
        "teams": teams,
        "max_cycles": max_cycles,
        "seed": seed,
        "resets": resets,
        "episode_ends": dict(sorted(reasons.items())),
        **counts,
        "errors": errors,
        "rss_mb_first": rss[0] if rss else None,
        "rss_mb_last": rss[-1] if rss else None,
        "rss_growth_mb": growth,
        "rss_checked": checked,
        "wall_s": wall,
        "steps_per_s": steps / wall,
        "passed": passed,
    }


def _reason_class(reason: str | None) -> str:
    """``"fall: humanoid_0, humanoid_1"`` → ``"fall"``; ``"unstable: <why>"`` keeps its why."""
    if reason is None:
        return "none"
    return "fall" if reason.startswith("fall:") else reason


def _table(results: list[dict]) -> str:
    lines = [
        "| robots | hand scale | steps | teams | resets | exceptions | non-finite obs / rewards | "
        "ends without reason | episode ends by reason | RSS growth [MB] | passed |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in results:
        ends = ", ".join(f"{k} {v}" for k, v in r["episode_ends"].items()) or "–"
        growth = f"{r['rss_growth_mb']:.1f}" + ("" if r["rss_checked"] else " (< 1000 resets)")
        lines.append(
            f"| {r['robots']} | {r['hand_scale']:g} | {r['steps']} | {r['teams']} | "
            f"{r['resets']} | "
            f"{r['exceptions']} | {r['nonfinite_observations']} / {r['nonfinite_rewards']} | "
            f"{r['ends_without_reason']} | {ends} | {growth} | {'yes' if r['passed'] else 'NO'} |"
        )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m coop_envs.soak", description=__doc__.split("\n\n")[0]
    )
    parser.add_argument("--steps", type=int, default=100_000, help="decision steps per run")
    parser.add_argument("--robots", type=int, nargs="+", choices=(2, 4), default=[2, 4])
    parser.add_argument("--hand-scales", type=float, nargs="+", default=[1.0, 40.0])
    parser.add_argument("--teams", type=int, default=32, help="teams of the batch")
    parser.add_argument("--max-cycles", type=int, default=50, help="decision steps per episode")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--json", metavar="PATH", help="also write the counts as JSON")
    parser.add_argument(
        "--progress-every",
        type=int,
        default=5000,
        metavar="N",
        help="a progress line on stderr every N env steps (0: none)",
    )
    args = parser.parse_args(argv)
    if args.steps < 1 or args.max_cycles < 1 or args.teams < 1:
        parser.error("--steps, --teams and --max-cycles must be ≥ 1")
    if args.progress_every < 0:
        parser.error(f"--progress-every must be ≥ 0, got {args.progress_every}")
    if any(not (math.isfinite(k) and k > 0) for k in args.hand_scales):
        parser.error(f"--hand-scales must be positive numbers, got {args.hand_scales}")
    results = [
        soak(n, args.steps, k, args.max_cycles, args.seed, args.teams, args.progress_every)
        for n in args.robots
        for k in args.hand_scales
    ]
    print(_table(results))
    for r in results:
        for message in r["errors"]:
            print(f"{r['robots']} robots, scale {r['hand_scale']:g}: {message}")
    if args.json:
        Path(args.json).write_text(json.dumps(results, indent=2))
    return 0 if all(r["passed"] for r in results) else 1


if __name__ == "__main__":
    sys.exit(main())
