"""Humanoids carrying a box under the analytic team controllers: ``python -m baselines.evaluate``.

::

    python -m baselines.evaluate --robots {2,4} \
        --controller {symmetry,leader_follower,position_only} --speed 0.1 --duration 20 \
        [--path straight | --path arc --radius R | --path waypoints --waypoints "x,y,ψ;…"] \
        [--start-ramp T] [--sensor-faults datasheet] [--gait-phase in_phase] --seed S \
        --json PATH [--plot DIR] [--video PATH]
    python -m baselines.evaluate --compare --robots 2 --seeds 0 1 2 --duration 20 --json PATH
        [--path …] [--table PATH]

The object's reference path (:mod:`coop_envs.cooperation.path`): straight along +x (default),
an arc of radius R [m] (positive turns left), or waypoints ``x,y,ψ`` [m, m, rad] in the initial
object frame joined smoothly; the JSON records it under ``path``. ``--start-ramp T`` raises
the reference's speed smoothly over T seconds instead of a step (docs/design.md, "The path's
start"). ``--sensor-faults NAME`` puts a preset of :class:`~coop_envs.envs.faults.SensorFaults`
between the sensors and the controller (the metrics stay on the true sensors;
docs/experiments/sensor-faults.md); the JSON records its sizes under ``sensor_faults``.
``--gait-phase in_phase`` makes every robot of a symmetry-type (or position-only) team start
walking with its stance on the object's +y side (``CarryConfig.gait_phase``; docs/design.md,
"The team's gait phase").

The scene is ``SceneConfig(n_robots=N)``: HRP-2-class humanoids facing each other across a box
(two pairs side by side for four), welded at the grasp frames (firm grasp, §6.1), physics dt
1 ms, control period 5 ms. The team controller (:class:`~coop_envs.controllers.carry.
CarryController`) sees only the robots' sensors, averaged over the substeps of each period.

Perturbations set by ``--seed``: the real object mass is the nominal one (which the controller
assumes) times a uniform factor in [0.9, 1.1], and a horizontal push of ``--push-force`` N
(default 20 N) for 0.1 s on the object in a random direction at a random time in the middle
third of the run.

Metrics (docs/design.md; :func:`coop_envs.envs.episode.episode_metrics` from every control period of
:class:`coop_envs.envs.core.CarryCore`, the environment's core with no residual):

* per robot: ``fell``, ``time_of_fall_s``, ``zmp_margin_min_m``, ``zmp_margin_mean_m`` — the
  ZMP from the ankle F/T against the support polygon of the soles that carry load (ground-truth
  sole poses), counted from 0.3 s (the ``grasp`` keyframe's contacts settle first);
* for the team: the internal wrenches F^I measured from the wrist F/T (hand wrenches mapped to O
  with the true hand and object poses, (6.38), split with the team basis, (6.65)); for each
  labelled internal wrench and for the team (the largest of them at each sample): the force
  error's ``peak_N``, ``rms_N`` and ``spikes`` (samples above ``--spike-threshold``, default
  50 N), the moment error's ``peak_Nm`` and ``rms_Nm``, all from 0.3 s on (the welds of the
  ``grasp`` keyframe settle with a transient of a few hundred N in the first 50 ms);
* the object's position and orientation tracking error against the reference (max and RMS) and
  the distance carried along x.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

from baselines.carry_plots import (
    plot_internal_wrench,
    plot_object_path,
    plot_run,
    plot_top_view,
    plot_zmp_x,
)
from baselines.video import make_renderer, render_frame, write_video
from coop_envs.controllers.carry import CONTROLLERS, GAIT_PHASES, CarryConfig
from coop_envs.cooperation.path import PATH_KINDS, PathError, make_path
from coop_envs.envs.config import EnvConfig
from coop_envs.envs.core import CarryCore
from coop_envs.envs.episode import EpisodeLog, episode_metrics
from coop_envs.envs.faults import SENSOR_FAULT_PRESETS, SensorFaults
from coop_envs.robot.registry import ROBOTS

__all__ = [
    "compare",
    "main",
    "markdown_table",
    "plot_comparison",
    "run_carry",
    "summary_row",
    "to_json",
    "without_series",
    "worst_object_error",
]


def run_carry(
    n_robots: int = 2,
    controller: str = "symmetry",
    speed: float = 0.1,
    duration: float = 20.0,
    seed: int = 0,
    push_force: float = 20.0,
    spike_threshold: float = 50.0,
    config: CarryConfig | None = None,
    record: bool = False,
    video: str | None = None,
    path: str = "straight",
    radius: float = 3.0,
    waypoints: tuple | str = (),
    start_ramp: float = 0.0,
    sensor_faults: SensorFaults | str | None = None,
    robot: str = "hrp2_like",
) -> dict:
    """Run one carrying episode and return its metrics (and, with ``record``, time series).

    The loop is :meth:`coop_envs.envs.core.CarryCore.control_step` with no residual, until
    ``duration``, the first fall or an unstable simulation; the metrics are
    :func:`coop_envs.envs.episode.episode_metrics`. ``controller_us_per_step`` is the team
    controller's wall time per control period [µs]; with ``record`` the series also hold
    ``controller_fi`` (the internal wrench the controller estimated, (K, 6(p−1))).
    ``sensor_faults`` is :class:`~coop_envs.envs.config.EnvConfig`'s (None, a
    :class:`~coop_envs.envs.faults.SensorFaults` or a preset's name). ``robot``: the
    humanoids (:data:`coop_envs.robot.registry.ROBOTS`; the G1 with its walking parameters,
    :meth:`~coop_envs.controllers.walking.WalkingControllerConfig.for_robot`).
    """
    if not (math.isfinite(duration) and duration > 0):
        raise ValueError(f"duration must be a positive number of seconds, got {duration}")
    if controller not in CONTROLLERS:
        raise ValueError(f"controller must be one of {list(CONTROLLERS)}, got {controller!r}")
    env_config = EnvConfig(
        n_robots=n_robots,
        controller=controller,
        speed=speed,
        path=path,
        path_radius=radius,
        waypoints=waypoints,
        start_ramp=start_ramp,
        push_force=push_force,
        carry_config=config,
        sensor_faults=sensor_faults,
        robot=robot,
    )
    core = CarryCore(env_config, duration=duration)
    log = EpisodeLog(core)
    core.reset(np.random.default_rng(seed))
    period = env_config.control_period
    renderer = make_renderer(core.model) if video else None
    frames = []
    wall0 = time.perf_counter()
    for k in range(round(duration / period)):
        record_k = core.control_step()
        if renderer is not None and k % 7 == 0:
            frames.append(render_frame(renderer, core.data, core.object_body))
        if record_k.unstable is not None or record_k.fell.any():
            break
    wall = time.perf_counter() - wall0
    metrics = episode_metrics(core, log, spike_threshold, record)
    result = {
        "robots": n_robots,
        "controller": controller,
        "speed_mps": speed,
        "duration_s": duration,
        "seed": seed,
        "object_mass_kg": core.nominal_mass * core.perturbation.mass_factor,
        "object_mass_assumed_kg": core.nominal_mass,
        "push": {
            "force_N": push_force,
            "time_s": core.perturbation.push_time,
            "direction_rad": core.perturbation.push_angle,
        },
        "sensor_faults": (
            None if env_config.sensor_faults is None else env_config.sensor_faults.describe()
        ),
        "wall_s": wall,
        "real_time_factor": metrics["sim_s"] / wall if wall > 0 else None,
        "controller_us_per_step": 1e6 * core.profile.totals["controller"] / len(log.records),
        **metrics,
    }
    if record:
        result["series"]["controller_fi"] = np.stack(
            [r.diagnostics.wrench_internal for r in log.records]
        )
    if renderer is not None:
        write_video(video, frames, 1.0 / (7 * period))
    return result


def without_series(result: dict) -> dict:
    return {k: v for k, v in result.items() if k != "series"}


def worst_object_error(results: list[dict]) -> float | None:
    """The largest ``object_position_error_max_m`` of ``results`` (episode metrics); None
    where no run lasted past the settle the metric starts from (not 0.0: no error was
    measured, which is not a perfect carry)."""
    errors = [
        r["object_position_error_max_m"]
        for r in results
        if r["object_position_error_max_m"] is not None
    ]
    return max(errors) if errors else None


def summary_row(results: list[dict]) -> dict:
    """Aggregate of one controller over seeds."""
    falls = sum(r["fell"] for r in results)
    margins = [
        m["zmp_margin_min_m"]
        for r in results
        for m in r["robots_metrics"]
        if m["zmp_margin_min_m"] is not None
    ]
    team = [r["internal"].get("team") for r in results if r["internal"].get("team")]
    return {
        "runs": len(results),
        "falls": falls,
        "zmp_margin_min_m": min(margins) if margins else None,
        "internal_force_peak_N_mean": float(np.mean([t["peak_N"] for t in team])) if team else None,
        "internal_force_peak_N_max": float(np.max([t["peak_N"] for t in team])) if team else None,
        "internal_force_rms_N_mean": float(np.mean([t["rms_N"] for t in team])) if team else None,
        "spikes_mean": float(np.mean([t["spikes"] for t in team])) if team else None,
        "internal_moment_peak_Nm_mean": (
            float(np.mean([t["peak_Nm"] for t in team])) if team else None
        ),
        "object_position_error_max_m": worst_object_error(results),
        "distance_carried_m_mean": float(np.mean([r["distance_carried_m"] for r in results])),
        "path_length_carried_m_mean": float(np.mean([r["path_length_carried_m"] for r in results])),
    }


def _run_job(job) -> dict:
    n_robots, controller, speed, duration, seed, kwargs = job
    return without_series(run_carry(n_robots, controller, speed, duration, seed, **kwargs))


def compare(
    n_robots: int, seeds, speed: float, duration: float, workers: int = 1, **kwargs
) -> dict:
    """Run every controller on the same seeds (in ``workers`` processes); return per-run
    results and a summary."""
    jobs = [(n_robots, c, speed, duration, s, kwargs) for c in CONTROLLERS for s in seeds]
    if workers > 1:
        from concurrent.futures import ProcessPoolExecutor

        with ProcessPoolExecutor(max_workers=workers) as pool:
            results = list(pool.map(_run_job, jobs))
    else:
        results = [_run_job(job) for job in jobs]
    runs = {c: [r for r in results if r["controller"] == c] for c in CONTROLLERS}
    return {
        "robots": n_robots,
        "robot": kwargs.get("robot", "hrp2_like"),
        "seeds": list(seeds),
        "speed_mps": speed,
        "duration_s": duration,
        "path": results[0]["path"],
        "summary": {c: summary_row(r) for c, r in runs.items()},
        "runs": runs,
    }


def _describe_robot(robot: str | None) -> str:
    """`` (g1)`` for a robot other than the default ``hrp2_like``, else nothing."""
    return "" if robot in (None, "hrp2_like") else f" ({robot})"


def markdown_table(comparison: dict) -> str:
    """The comparison as a markdown table."""

    def fmt(value, scale=1.0, digits=1):
        return "–" if value is None else f"{value * scale:.{digits}f}"

    lines = [
        f"{comparison['robots']} humanoids{_describe_robot(comparison.get('robot'))}, "
        f"{comparison['speed_mps']} m/s, "
        f"{comparison['duration_s']} s, seeds {comparison['seeds']}, "
        f"path {_describe_path(comparison.get('path'))}",
        "",
        "| controller | falls | min ZMP margin [mm] | F^I peak [N] mean / max | F^I rms [N] | "
        "spikes | m^I peak [N·m] | max object error [mm] | travelled [m] |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for name, row in comparison["summary"].items():
        lines.append(
            f"| {name} | {row['falls']}/{row['runs']} | {fmt(row['zmp_margin_min_m'], 1e3)} | "
            f"{fmt(row['internal_force_peak_N_mean'])} / {fmt(row['internal_force_peak_N_max'])} | "
            f"{fmt(row['internal_force_rms_N_mean'])} | {fmt(row['spikes_mean'])} | "
            f"{fmt(row['internal_moment_peak_Nm_mean'])} | "
            f"{fmt(row['object_position_error_max_m'], 1e3)} | "
            f"{fmt(row['path_length_carried_m_mean'], 1.0, 2)} |"
        )
    return "\n".join(lines) + "\n"


def _describe_path(path: dict | None) -> str:
    if not path or path.get("kind") == "straight":
        return "straight"
    if path["kind"] == "arc":
        return f"arc R = {path['radius_m']:g} m"
    return f"waypoints {path['waypoints']}"


def to_json(value):
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    raise TypeError(f"not JSON serialisable: {type(value).__name__}")


def plot_comparison(
    n_robots: int, seed: int, speed: float, duration: float, directory: str | Path, **kwargs
) -> list[Path]:
    """Run the three controllers on one seed and write the comparison plots (Figs. 6.25 and 6.28
    layouts of :mod:`baselines.carry_plots`, the object path and the symmetry type's top view;
    file names end in ``_{path}`` for a path other than straight)."""
    kind = kwargs.get("path", "straight")
    tag = f"{n_robots}robots" + ("" if kind == "straight" else f"_{kind}")
    out = Path(directory)
    out.mkdir(parents=True, exist_ok=True)
    runs = {
        c: run_carry(n_robots, c, speed, duration, seed, record=True, **kwargs)
        for c in ("symmetry", "position_only", "leader_follower")
    }
    return [
        plot_internal_wrench(
            {k: runs[k] for k in ("position_only", "symmetry")},
            out / f"fig6_25_internal_wrench_{tag}.png",
        ),
        plot_zmp_x(
            {k: runs[k] for k in ("leader_follower", "symmetry")},
            out / f"fig6_28_zmp_x_{tag}.png",
        ),
        plot_object_path(runs, out / f"object_path_{tag}.png"),
        plot_top_view(runs["symmetry"], out / f"top_view_{tag}.png"),
    ]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m baselines.evaluate", description=__doc__.split("\n\n")[0]
    )
    parser.add_argument("--robots", type=int, choices=(2, 4), default=2)
    parser.add_argument(
        "--robot", choices=ROBOTS, default="hrp2_like", help="the humanoid model (g1: extra [g1])"
    )
    parser.add_argument("--controller", choices=CONTROLLERS, default="symmetry")
    parser.add_argument("--speed", type=float, default=0.1, help="object speed on its path [m/s]")
    parser.add_argument("--path", choices=PATH_KINDS, default="straight", help="object path")
    parser.add_argument(
        "--radius", type=float, default=3.0, help="arc radius [m], positive turns left"
    )
    parser.add_argument(
        "--waypoints", default="", help='"x,y,ψ;…" in the initial object frame [m, m, rad]'
    )
    parser.add_argument(
        "--start-ramp",
        type=float,
        default=0.0,
        help="the reference's speed rises over this time [s]; 0: a step",
    )
    parser.add_argument(
        "--sensor-faults",
        choices=SENSOR_FAULT_PRESETS,
        help="a preset of sensor faults between the sensors and the controller",
    )
    parser.add_argument(
        "--gait-phase",
        choices=GAIT_PHASES,
        help="which foot each robot swings first (CarryConfig.gait_phase; default 'planner')",
    )
    parser.add_argument("--duration", type=float, default=20.0, help="simulated time [s]")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--seeds", type=int, nargs="+", help="seeds of --compare")
    parser.add_argument("--push-force", type=float, default=20.0, help="push on the object [N]")
    parser.add_argument("--spike-threshold", type=float, default=50.0, help="[N]")
    parser.add_argument("--compare", action="store_true", help="run all three controllers")
    parser.add_argument("--workers", type=int, default=1, help="processes for --compare")
    parser.add_argument("--json", required=True, metavar="PATH")
    parser.add_argument("--table", metavar="PATH", help="markdown table of --compare")
    parser.add_argument("--plot", metavar="DIR", help="write PNG plots here")
    parser.add_argument("--video", metavar="PATH", help="write an MP4 (offscreen GL)")
    args = parser.parse_args(argv)
    common = {
        "push_force": args.push_force,
        "spike_threshold": args.spike_threshold,
        "path": args.path,
        "radius": args.radius,
        "waypoints": args.waypoints,
        "start_ramp": args.start_ramp,
        "sensor_faults": args.sensor_faults,
        "robot": args.robot,
    }
    if args.gait_phase is not None:
        common["config"] = CarryConfig(gait_phase=args.gait_phase)
    try:
        make_path(args.path, args.speed, 0.0, args.radius, args.waypoints, args.start_ramp)
    except PathError as error:
        parser.error(str(error))
    if args.compare:
        seeds = args.seeds if args.seeds else [args.seed]
        comparison = compare(
            args.robots, seeds, args.speed, args.duration, workers=args.workers, **common
        )
        Path(args.json).write_text(json.dumps(comparison, indent=2, default=to_json))
        table = markdown_table(comparison)
        print(table)
        if args.table:
            Path(args.table).write_text(table)
        if args.plot:
            plot_comparison(args.robots, seeds[0], args.speed, args.duration, args.plot, **common)
        return 0
    result = run_carry(
        args.robots,
        args.controller,
        args.speed,
        args.duration,
        args.seed,
        record=bool(args.plot),
        video=args.video,
        **common,
    )
    if args.plot:
        plot_run(result, args.plot)
    Path(args.json).write_text(json.dumps(without_series(result), indent=2, default=to_json))
    summary = {
        "fell": result["fell"],
        "internal_team": result["internal"].get("team"),
        "object_position_error_max_m": result["object_position_error_max_m"],
        "distance_carried_m": result["distance_carried_m"],
        "real_time_factor": result["real_time_factor"],
    }
    print(json.dumps(summary, indent=2, default=to_json))
    return 0


if __name__ == "__main__":
    sys.exit(main())
