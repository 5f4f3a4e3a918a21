"""Humanoids carrying a box under the analytic team controllers: ``python -m baselines.evaluate``.

::

    python -m baselines.evaluate --robots {2,4} \
        --controller {symmetry,leader_follower,position_only} --speed 0.1 --duration 20 \
        --seed S --json PATH [--plot DIR] [--video PATH]
    python -m baselines.evaluate --compare --robots 2 --seeds 0 1 2 --duration 20 --json PATH
        [--table PATH]

The scene is ``SceneConfig(n_robots=N)``: HRP-2-class humanoids facing each other across a box
(two pairs side by side for four), welded at the grasp frames (firm grasp, §6.1), physics dt
1 ms, control period 5 ms. The team controller (:class:`~coop_envs.controllers.carry.
CarryController`) sees only the robots' sensors, averaged over the substeps of each period.

Perturbations set by ``--seed``: the real object mass is the nominal one (which the controller
assumes) times a uniform factor in [0.9, 1.1], and a horizontal push of ``--push-force`` N
(default 20 N) for 0.1 s on the object in a random direction at a random time in the middle
third of the run.

Metrics (DESIGN.md, computed by :mod:`coop_envs.metrics`):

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
from dataclasses import asdict
from pathlib import Path

import numpy as np

from baselines.walk import apply_command, sole_poses
from coop_envs.controllers.carry import (
    CONTROLLERS,
    CarryConfig,
    CarryController,
    carry_basis,
)
from coop_envs.envs.core import robot_readings
from coop_envs.metrics import (
    FallCriterion,
    internal_wrench_stats,
    orientation_error,
    torso_tilt,
    zmp_margin_stats,
)
from coop_envs.robot.model import HumanoidModel
from coop_envs.sim import Scene, SceneConfig, SensorReadout
from coop_envs.sim.scene import OBJECT_BODY
from coop_envs.sim.stability import unstable_reason
from coop_envs.spatial import wrenches_to_point
from coop_envs.walking.support import SoleGeometry, signed_distance, support_polygon

__all__ = [
    "compare",
    "main",
    "markdown_table",
    "run_carry",
    "summary_row",
    "to_json",
    "without_series",
]

# The ZMP margin is counted from this time [s]: the keyframe's contacts settle first, as in
# baselines.walk.
_SETTLE_S = 0.3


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
) -> dict:
    """Run one carrying episode and return its metrics (and, with ``record``, time series)."""
    if not (math.isfinite(duration) and duration > 0):
        raise ValueError(f"duration must be a positive number of seconds, got {duration}")
    if controller not in CONTROLLERS:
        raise ValueError(f"controller must be one of {list(CONTROLLERS)}, got {controller!r}")
    rng = np.random.default_rng(seed)
    nominal = Scene(SceneConfig(n_robots=n_robots))
    nominal_mass = float(nominal.model.body(OBJECT_BODY).mass[0])
    mass_factor = float(rng.uniform(0.9, 1.1))
    scene = Scene(SceneConfig(n_robots=n_robots, object_mass=nominal_mass * mass_factor))
    model = scene.model
    data = scene.make_data("grasp")
    readout = SensorReadout(scene)
    humanoid = HumanoidModel(scene.config.robot)
    n = n_robots
    obj = model.body(OBJECT_BODY).id
    feet0 = np.stack([sole_poses(scene, data, i) for i in range(n)])
    grasp_sites = np.stack([r.grasp_sites for r in scene.robots])  # (n, 2)
    hands0 = (
        data.site_xpos[grasp_sites].copy(),
        data.site_xmat[grasp_sites].reshape(n, 2, 3, 3).copy(),
    )
    base = config if config is not None else CarryConfig()
    config = CarryConfig(**{**base.__dict__, "controller": controller, "speed": speed})
    team = CarryController(
        humanoid,
        feet0,
        hands0,
        data.xpos[obj].copy(),
        data.xmat[obj].reshape(3, 3).copy(),
        nominal_mass,
        config,
    )
    basis = carry_basis(n)
    period = scene.config.control_period
    n_sub = scene.n_substeps
    n_periods = round(duration / period)
    push_time = float(rng.uniform(duration / 3, 2 * duration / 3))
    push_angle = float(rng.uniform(-math.pi, math.pi))
    push = push_force * np.array([math.cos(push_angle), math.sin(push_angle), 0.0])
    fall = FallCriterion()
    waists = np.array([r.waist_body for r in scene.robots])
    nominal_height = data.xpos[waists, 2].copy()
    sole = SoleGeometry(*(2 * model.geom_size[scene.robots[0].sole_geoms[0], :2]))
    rotation0 = data.xmat[obj].reshape(3, 3).copy()
    renderer = _make_renderer(model) if video else None
    frames = []

    margins = np.full((n_periods, n), np.nan)
    internal = np.full((n_periods, 6 * (n * 2 - 1)), np.nan)
    position_error = np.full(n_periods, np.nan)
    orientation_err = np.full(n_periods, np.nan)
    series = {k: [] for k in ("t", "object", "object_ref", "zmp", "zmp_bounds_x", "controller_fi")}
    fell = np.zeros(n, dtype=bool)
    time_of_fall = [None] * n
    reason = None
    timings = []
    k_done = 0
    x0 = float(data.xpos[obj, 0])
    reading = readout.read(data)
    wall0 = time.perf_counter()
    for k in range(n_periods):
        t = k * period
        outputs, diag = team.step(robot_readings(reading, n))
        for i, output in enumerate(outputs):
            apply_command(scene, data, i, output)
        timings.append(sum(o.diagnostics.timings.total for o in outputs))
        push_on = push_force > 0 and push_time <= t < push_time + 0.1
        data.xfrc_applied[obj, :3] = push if push_on else 0.0
        reading = readout.step_averaged(data, n_sub)
        reason = unstable_reason(data)
        k_done = k + 1
        if reason is not None:
            break
        t_end = t + period
        # team metrics from the measured wrist wrenches, with the true poses
        rotations = data.site_xmat[grasp_sites].reshape(2 * n, 3, 3)
        positions = data.site_xpos[grasp_sites].reshape(2 * n, 3)
        wrench_object = wrenches_to_point(
            rotations, positions - data.xpos[obj], reading.hand_wrench.reshape(2 * n, 6)
        )
        _, internal[k] = basis.split(wrench_object.ravel())
        reference = team.object_reference(t_end)
        position_error[k] = float(np.linalg.norm(data.xpos[obj] - reference))
        orientation_err[k] = orientation_error(data.xmat[obj].reshape(3, 3), rotation0)
        zmp = readout.zmp(data, reading)
        bounds = np.full((n, 2), np.nan)
        for i in range(n):
            if bool(zmp.valid[i]) and t_end > _SETTLE_S:
                polygon = support_polygon(sole_poses(scene, data, i), zmp.in_contact[i], sole)
                margins[k, i] = signed_distance(zmp.zmp[i, :2], polygon)
                bounds[i] = polygon[:, 0].min(), polygon[:, 0].max()
            if not fell[i]:
                rot = data.xmat[waists[i]].reshape(3, 3)
                if fall.has_fallen(data.xpos[waists[i], 2], nominal_height[i], torso_tilt(rot)):
                    fell[i], time_of_fall[i] = True, t_end
        if record:
            series["t"].append(t_end)
            series["object"].append(data.xpos[obj].copy())
            series["object_ref"].append(reference)
            series["zmp"].append(np.where(zmp.valid[:, None], zmp.zmp[:, :2], np.nan))
            series["zmp_bounds_x"].append(bounds)
            series["controller_fi"].append(diag.wrench_internal)
        if renderer is not None and k % 7 == 0:
            frames.append(_render(renderer, data, obj))
        if fell.any():
            break
    wall = time.perf_counter() - wall0
    sim_s = k_done * period
    valid = slice(0, k_done)
    result = {
        "robots": n,
        "controller": controller,
        "speed_mps": speed,
        "duration_s": duration,
        "seed": seed,
        "object_mass_kg": nominal_mass * mass_factor,
        "object_mass_assumed_kg": nominal_mass,
        "push": {"force_N": push_force, "time_s": push_time, "direction_rad": push_angle},
        "unstable": reason is not None,
        "unstable_reason": reason,
        "sim_s": sim_s,
        "wall_s": wall,
        "real_time_factor": sim_s / wall if wall > 0 else None,
        "controller_us_per_step": float(np.mean(timings)) if timings else None,
        "robots_metrics": [],
        "internal": {},
        "internal_labels": list(basis.labels),
        "spike_threshold_N": spike_threshold,
    }
    for i in range(n):
        column = margins[valid, i]
        stats = zmp_margin_stats(column) if np.isfinite(column).any() else None
        result["robots_metrics"].append(
            {
                "fell": bool(fell[i]),
                "time_of_fall_s": time_of_fall[i],
                "zmp_margin_min_m": None if stats is None else stats.min_m,
                "zmp_margin_mean_m": None if stats is None else stats.mean_m,
            }
        )
    measured = internal[valid]
    measured = measured[np.all(np.isfinite(measured), axis=1)]
    settled = measured[round(_SETTLE_S / period) :]  # the keyframe's welds settle first
    desired = team.law.internal_desired
    if settled.shape[0]:
        per_label = settled.reshape(-1, len(basis.labels), 6)
        desired_rows = desired.reshape(len(basis.labels), 6)
        for j, label in enumerate(basis.labels):
            s = internal_wrench_stats(per_label[:, j], desired_rows[j], spike_threshold)
            result["internal"][label] = asdict(s)
        error = per_label - desired_rows
        worst = np.argmax(np.linalg.norm(error[:, :, :3], axis=2), axis=1)
        team_series = error[np.arange(error.shape[0]), worst]
        s = internal_wrench_stats(team_series, np.zeros(6), spike_threshold)
        result["internal"]["team"] = asdict(s)
    finite = position_error[valid][np.isfinite(position_error[valid])]
    result["object_position_error_max_m"] = float(finite.max()) if finite.size else None
    result["object_position_error_rms_m"] = (
        float(np.sqrt(np.mean(finite**2))) if finite.size else None
    )
    finite = orientation_err[valid][np.isfinite(orientation_err[valid])]
    result["object_orientation_error_max_rad"] = float(finite.max()) if finite.size else None
    result["distance_carried_m"] = float(data.xpos[obj, 0] - x0)
    result["fell"] = bool(fell.any())
    if record:
        result["series"] = {k: np.asarray(v) for k, v in series.items()}
        result["series"]["internal"] = measured
    if renderer is not None:
        from baselines.walk import _write_video

        _write_video(video, frames, 1.0 / (7 * period))
    return result


def _make_renderer(model):
    from baselines.walk import _make_renderer as make

    return make(model)


def _render(renderer, data, body):
    from baselines.walk import _render as render

    return render(renderer, data, body)


def without_series(result: dict) -> dict:
    return {k: v for k, v in result.items() if k != "series"}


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
        "object_position_error_max_m": max(
            (r["object_position_error_max_m"] or 0.0) for r in results
        ),
        "distance_carried_m_mean": float(np.mean([r["distance_carried_m"] for r in results])),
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
        "seeds": list(seeds),
        "speed_mps": speed,
        "duration_s": duration,
        "summary": {c: summary_row(r) for c, r in runs.items()},
        "runs": runs,
    }


def markdown_table(comparison: dict) -> str:
    """The comparison as a markdown table."""

    def fmt(value, scale=1.0, digits=1):
        return "–" if value is None else f"{value * scale:.{digits}f}"

    lines = [
        f"{comparison['robots']} humanoids, {comparison['speed_mps']} m/s, "
        f"{comparison['duration_s']} s, seeds {comparison['seeds']}",
        "",
        "| controller | falls | min ZMP margin [mm] | F^I peak [N] mean / max | F^I rms [N] | "
        "spikes | m^I peak [N·m] | max object error [mm] | carried [m] |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for name, row in comparison["summary"].items():
        lines.append(
            f"| {name} | {row['falls']}/{row['runs']} | {fmt(row['zmp_margin_min_m'], 1e3)} | "
            f"{fmt(row['internal_force_peak_N_mean'])} / {fmt(row['internal_force_peak_N_max'])} | "
            f"{fmt(row['internal_force_rms_N_mean'])} | {fmt(row['spikes_mean'])} | "
            f"{fmt(row['internal_moment_peak_Nm_mean'])} | "
            f"{fmt(row['object_position_error_max_m'], 1e3)} | "
            f"{fmt(row['distance_carried_m_mean'], 1.0, 2)} |"
        )
    return "\n".join(lines) + "\n"


def to_json(value):
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    raise TypeError(f"not JSON serialisable: {type(value).__name__}")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m baselines.evaluate", description=__doc__.split("\n\n")[0]
    )
    parser.add_argument("--robots", type=int, choices=(2, 4), default=2)
    parser.add_argument("--controller", choices=CONTROLLERS, default="symmetry")
    parser.add_argument("--speed", type=float, default=0.1, help="object speed along x [m/s]")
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
    common = {"push_force": args.push_force, "spike_threshold": args.spike_threshold}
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
            from baselines.carry_plots import plot_comparison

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
        from baselines.carry_plots import plot_run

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
