"""One humanoid stands, then walks at a commanded speed and turn rate: ``python -m baselines.walk``.

::

    python -m baselines.walk --speed 0.1 --turn-rate 0.0 --duration 30 --seed 0 --json out.json \
        [--robot hrp2_like|hoap2_like|g1] [--plot DIR] [--video PATH]

The scene is ``SceneConfig(n_robots=1, with_object=False, robot=...)`` (HRP-2 class by default,
physics dt 1 ms, control period 5 ms, stiff floor). The robot starts in the ``stand`` keyframe
and is controlled by
:class:`~coop_envs.controllers.walking.WalkingController`, which sees only its own sensors: each
period the read-out is averaged over the physics substeps (a single sample aliases the contact
forces, docs/design.md). The command is zero for ``--stand-time`` seconds, then
``(speed, turn-rate)``.

Perturbations set by ``--seed`` (documented sizes, which the controller is meant to survive):

* joint offsets: every joint of the initial posture is moved by a uniform random offset in
  ±0.015 rad (legs ±0.01 rad); the base is then lowered or raised so that the lowest sole corner
  touches the floor;
* a push: a horizontal force of ``--push-force`` N (default 40 N) in a random direction, on the
  waist through ``data.xfrc_applied`` for ``--push-duration`` s (default 0.1 s, an impulse of
  4 N·s, ≈ 0.07 m/s of CoM velocity for 56 kg), at a uniformly random time in
  [stand-time + 2 s, duration − 3 s] (or in the middle third for short runs); ``--push-force 0``
  disables it.

Measured ZMP margin, from ``settle_time`` (0.3 s) on, since the randomly perturbed initial
posture first lands on its soles, an impact that is part of neither standing nor walking: the
ZMP from the ankle F/T sensors (``SensorReadout.zmp``, substep-averaged) against the support
polygon of the feet that carry at least 1 % of the weight (the same contact threshold as the
ZMP itself), with the sole poses from the simulator (ground truth). At
touch-down and lift-off a foot enters or leaves the polygon exactly when its load crosses that
threshold, so the ZMP, a load-weighted mean of the per-foot CoPs, is compared with the hull of
the soles that actually carry it; no instant is skipped. Samples with no foot in contact are NaN
and skipped by ``zmp_margin_stats`` (they would mean a fall).

``zmp_error_rms_m``: RMS of the measured minus the planned ZMP (the desired ZMP of the DCM
feedback departs from the plan on purpose, so this is a tracking figure, not a target).
``heading_change_rad``: the soles' mean heading accumulated over the run.

Distance: the displacement of the waist's ground projection from the moment the command starts
to the end, against the displacement of the commanded unicycle path over the same time (both
straight-line, so a turning path is compared chord to chord); ``path_length_m`` gives the
commanded arc length as well.

Instability: NaN/inf in ``qpos``/``qacc`` or a MuJoCo warning (e.g. ``mjWARN_BADQACC``) ends the
run and is reported as ``unstable`` with its reason in the JSON, never as a crash.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

# rendering needs an offscreen backend chosen before mujoco is imported (--video)
os.environ.setdefault("MUJOCO_GL", "egl")

import mujoco
import numpy as np

from baselines.video import VideoUnavailableError, make_renderer, render_frame, write_video
from coop_envs.controllers.walking import (
    WalkingCommand,
    WalkingController,
    WalkingControllerConfig,
)
from coop_envs.metrics import FallCriterion, torso_tilt, zmp_margin_stats
from coop_envs.robot.g1.source import G1NotInstalledError
from coop_envs.robot.model import HumanoidModel
from coop_envs.robot.registry import ROBOTS
from coop_envs.sim.scene import Scene, SceneConfig
from coop_envs.sim.sensors import SensorReading, SensorReadout
from coop_envs.sim.stability import unstable_reason
from coop_envs.walking.footsteps import mean_heading, wrap_angle
from coop_envs.walking.support import SoleGeometry, signed_distance, support_polygon

__all__ = ["apply_command", "main", "run_walk", "sole_poses", "to_jsonable"]

JSON_KEYS = (
    "fell",
    "time_of_fall_s",
    "unstable",
    "distance_m",
    "commanded_distance_m",
    "path_length_m",
    "distance_ratio",
    "zmp_margin_min_m",
    "zmp_margin_mean_m",
    "zmp_error_rms_m",
    "n_steps",
    "sim_s",
    "wall_s",
    "real_time_factor",
    "controller_us_per_step",
    "controller_us_breakdown",
)


def apply_command(scene: Scene, data: mujoco.MjData, robot: int, output) -> None:
    """Write a controller's q_des, q̇_des, τ_ff (each (joints,)) into ``data.ctrl`` of ``robot``."""
    index = scene.robots[robot]
    data.ctrl[index.position_actuators] = output.q_des
    data.ctrl[index.velocity_actuators] = output.qdot_des
    data.ctrl[index.torque_actuators] = output.tau_ff


def sole_poses(scene: Scene, data: mujoco.MjData, robot: int = 0) -> np.ndarray:
    """(2, 3) ground-truth planar poses ``[x, y, ψ]`` of the soles (from the simulator)."""
    sites = scene.robots[robot].sole_sites
    rot = data.site_xmat[sites].reshape(2, 3, 3)
    return np.column_stack([data.site_xpos[sites, :2], np.arctan2(rot[:, 1, 0], rot[:, 0, 0])])


def _perturb(scene: Scene, data: mujoco.MjData, rng: np.random.Generator) -> None:
    index = scene.robots[0]
    joints = data.qpos[index.qpos][7:]
    offsets = rng.uniform(-0.015, 0.015, scene.robot_spec.num_actuated)
    offsets[scene.robot_spec.leg_joint_indices.ravel()] *= 0.01 / 0.015
    data.qpos[index.qpos.start + 7 : index.qpos.stop] = joints + offsets
    mujoco.mj_kinematics(scene.model, data)
    lowest = np.inf
    for geom in index.sole_geoms:
        half = scene.model.geom_size[geom]
        corners = np.array([[sx, sy, -1.0] for sx in (-1, 1) for sy in (-1, 1)]) * half
        world = data.geom_xpos[geom] + corners @ data.geom_xmat[geom].reshape(3, 3).T
        lowest = min(lowest, float(world[:, 2].min()))
    data.qpos[index.qpos.start + 2] -= lowest
    mujoco.mj_forward(scene.model, data)


def _unicycle(speed: float, turn_rate: float, duration: float) -> tuple[np.ndarray, float]:
    """Displacement (2,) in the start heading frame and arc length of the commanded path."""
    if abs(turn_rate) < 1e-9:
        return np.array([speed * duration, 0.0]), abs(speed) * duration
    radius = speed / turn_rate
    angle = turn_rate * duration
    return np.array([radius * math.sin(angle), radius * (1 - math.cos(angle))]), abs(
        speed * duration
    )


def _draw_push(
    rng: np.random.Generator, duration: float, stand_time: float, push_force: float
) -> tuple[float, float, np.ndarray]:
    """The push's start [s], direction [rad] and force (3,) [N]: at a uniform time from 2 s
    after the stand until 3 s before the end (the middle third of a shorter run), in a
    uniform direction of the ground plane."""
    start_push = stand_time + 2.0
    end_push = duration - 3.0
    if end_push <= start_push:
        start_push, end_push = duration / 3, 2 * duration / 3
    push_time = float(rng.uniform(start_push, end_push))
    push_angle = float(rng.uniform(-math.pi, math.pi))
    return (
        push_time,
        push_angle,
        push_force * np.array([math.cos(push_angle), math.sin(push_angle), 0.0]),
    )


@dataclass
class _Tally:
    """What :func:`run_walk`'s loop counts, period by period."""

    margins: np.ndarray  # (K,) signed ZMP margin [m], NaN before the settle or without a ZMP
    zmp_errors: list = field(default_factory=list)  # (2,) measured − planned ZMP [m]
    timings: list = field(default_factory=list)  # the controller's timings of each period
    n_steps: int = 0
    heading_change: float = 0.0  # [rad] summed wrapped increments of the soles' heading
    periods: int = 0  # control periods simulated
    fell: bool = False
    time_of_fall: float | None = None
    reason: str | None = None  # why the simulation went unstable, or None


def _record_period(
    series: dict, t: float, diag, zmp, com: np.ndarray, margin: float, feet, polygon
):
    """Append one period's values to the recorded series (``record``)."""
    series["t"].append(t)
    series["zmp_planned"].append(diag.zmp_planned)
    series["zmp_desired"].append(diag.zmp_desired)
    series["zmp_measured"].append(zmp.zmp[0, :2] if zmp.valid[0] else [np.nan] * 2)
    series["com"].append(com)
    series["com_planned"].append(diag.com_planned)
    series["margin"].append(margin)
    series["feet"].append(feet)
    series["support"].append(
        np.full(4, np.nan)
        if polygon is None
        else np.concatenate([polygon.min(axis=0), polygon.max(axis=0)])
    )
    if diag.touchdown:
        series["touchdowns"].append(feet)


def _outcome(
    tally: _Tally,
    speed: float,
    turn_rate: float,
    stand_time: float,
    period: float,
    distance: float,
    wall: float,
) -> dict:
    """The metrics of an episode from its tally (the keys of :func:`run_walk` from ``fell``
    on), the distance walked [m] and the loop's wall time [s]."""
    sim_s = tally.periods * period
    commanded_time = max(0.0, sim_s - stand_time)
    displacement, arc = _unicycle(speed, turn_rate, commanded_time)
    commanded = float(np.linalg.norm(displacement))
    valid = tally.margins[: tally.periods]
    stats = zmp_margin_stats(valid) if np.isfinite(valid).any() else None
    timing = np.array(tally.timings)  # (n, 7)
    fields = tally.timings[0]._fields if tally.timings else ()
    mean_timing = {f: float(timing[:, i].mean()) for i, f in enumerate(fields)}
    control_cost = mean_timing.get("preview", 0) + mean_timing.get("ik", 0)
    control_cost += mean_timing.get("planner", 0)
    errors = np.array(tally.zmp_errors)
    return {
        "fell": tally.fell,
        "time_of_fall_s": tally.time_of_fall,
        "unstable": tally.reason is not None,
        "unstable_reason": tally.reason,
        "distance_m": distance,
        "commanded_distance_m": commanded,
        "heading_change_rad": tally.heading_change,
        "commanded_heading_change_rad": turn_rate * commanded_time,
        "path_length_m": arc,
        "distance_ratio": distance / commanded if commanded > 0 else None,
        "zmp_margin_min_m": None if stats is None else stats.min_m,
        "zmp_margin_mean_m": None if stats is None else stats.mean_m,
        "zmp_error_rms_m": float(np.sqrt((errors**2).sum(1).mean())) if errors.size else None,
        "n_steps": tally.n_steps,
        "sim_s": sim_s,
        "wall_s": wall,
        "real_time_factor": sim_s / wall if wall > 0 else None,
        "controller_us_per_step": control_cost,
        "controller_us_breakdown": mean_timing,
    }


def run_walk(
    speed: float = 0.1,
    turn_rate: float = 0.0,
    duration: float = 10.0,
    seed: int = 0,
    stand_time: float = 1.0,
    settle_time: float = 0.3,
    push_force: float = 40.0,
    push_duration: float = 0.1,
    config: WalkingControllerConfig | None = None,
    record: bool = False,
    video: str | None = None,
    robot: str = "hrp2_like",
) -> dict:
    """Run one episode and return the metrics (and, with ``record``, the time series).

    ``config`` defaults to the robot's walking configuration
    (:meth:`WalkingControllerConfig.for_robot`)."""
    if not (duration > 0 and math.isfinite(duration)):
        raise ValueError(f"duration must be a positive number of seconds, got {duration}")
    scene = Scene(SceneConfig(n_robots=1, with_object=False, robot=robot))
    if config is None:
        config = WalkingControllerConfig.for_robot(robot)
    model = scene.model
    data = scene.make_data("stand")
    rng = np.random.default_rng(seed)
    _perturb(scene, data, rng)
    readout = SensorReadout(scene)
    humanoid = HumanoidModel(scene.config.robot)
    index = scene.robots[0]
    feet0 = sole_poses(scene, data)
    controller = WalkingController(humanoid, feet0, config)
    period = scene.config.control_period
    n_sub = scene.n_substeps
    n_periods = round(duration / period)
    push_time, push_angle, push = _draw_push(rng, duration, stand_time, push_force)
    fall = FallCriterion()
    nominal_height = float(data.xpos[index.waist_body, 2])
    sole = SoleGeometry(*(2 * scene.model.geom_size[index.sole_geoms[0], :2]))
    renderer = make_renderer(model) if video else None
    frames = []

    series = {k: [] for k in ("t", "zmp_planned", "zmp_desired", "zmp_measured", "com", "margin")}
    series.update({"com_planned": [], "feet": [], "touchdowns": [], "support": []})
    tally = _Tally(margins=np.full(n_periods, np.nan))
    margins = tally.margins
    start_xy = None
    last_heading = mean_heading(feet0[:, 2])
    wall0 = time.perf_counter()
    t = 0.0
    reading = readout.read(data)
    for k in range(n_periods):
        t = k * period
        single = SensorReading(*(values[0] for values in reading))  # robot 0
        if t < stand_time:
            command = WalkingCommand(base_velocity=(0.0, 0.0))
        else:
            command = WalkingCommand(base_velocity=(speed, turn_rate))
            if start_xy is None:
                start_xy = data.xpos[index.waist_body, :2].copy()
        output = controller.step(single, command)
        apply_command(scene, data, 0, output)
        diag = output.diagnostics
        tally.timings.append(diag.timings)
        tally.n_steps += int(diag.touchdown)
        push_on = push_force > 0 and push_time <= t < push_time + push_duration
        data.xfrc_applied[index.waist_body, :3] = push if push_on else 0.0
        reading = readout.step_averaged(data, n_sub)
        reason = unstable_reason(data)
        if reason is None and not all(np.all(np.isfinite(f)) for f in reading):
            reason = "NaN or inf in the sensor readings"
        tally.periods = k + 1
        tally.reason = reason
        if reason is not None:
            break
        # metrics: ZMP (substep-averaged F/T) against the support of the loaded feet
        zmp = readout.zmp(data, reading)
        feet = sole_poses(scene, data)
        heading = mean_heading(feet[:, 2])
        tally.heading_change += float(wrap_angle(heading - last_heading))
        last_heading = heading
        polygon = None
        if bool(zmp.valid[0]):
            polygon = support_polygon(feet, zmp.in_contact[0], sole)
            if t >= settle_time:
                margins[k] = signed_distance(zmp.zmp[0, :2], polygon)
                tally.zmp_errors.append(zmp.zmp[0, :2] - diag.zmp_planned)
        rot = data.xmat[index.waist_body].reshape(3, 3)
        height = float(data.xpos[index.waist_body, 2])
        if fall.has_fallen(height, nominal_height, torso_tilt(rot)):
            tally.fell, tally.time_of_fall = True, t + period
            break
        if record:
            com = data.subtree_com[index.waist_body].copy()
            _record_period(series, t + period, diag, zmp, com, margins[k], feet, polygon)
        if renderer is not None and k % 7 == 0:  # ≈ 28.6 fps of 5 ms periods
            frames.append(render_frame(renderer, data, index.waist_body))
    wall = time.perf_counter() - wall0
    distance = 0.0
    if start_xy is not None:
        distance = float(np.linalg.norm(data.xpos[index.waist_body, :2] - start_xy))
    result = {
        "robot": robot,
        "speed_mps": speed,
        "turn_rate_radps": turn_rate,
        "duration_s": duration,
        "seed": seed,
        "stand_time_s": stand_time,
        "settle_time_s": settle_time,
        "push": {
            "force_N": push_force,
            "duration_s": push_duration,
            "time_s": push_time if push_force > 0 else None,
            "direction_rad": push_angle,
        },
        **_outcome(tally, speed, turn_rate, stand_time, period, distance, wall),
    }
    if record:
        result["series"] = {k: np.asarray(v) for k, v in series.items()}
        result["sole"] = (sole.length, sole.width)
    if renderer is not None:
        write_video(video, frames, 1.0 / (7 * period))
    return result


def to_jsonable(value):
    """A :func:`run_walk` result as :func:`json.dumps` takes it: without the recorded
    ``series`` and ``sole`` (at any depth), numpy scalars as Python numbers."""
    if isinstance(value, dict):
        return {k: to_jsonable(v) for k, v in value.items() if k not in ("series", "sole")}
    if isinstance(value, (np.floating, np.integer)):
        return value.item()
    return value


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m baselines.walk", description=__doc__.split("\n\n")[0]
    )
    parser.add_argument("--speed", type=float, default=0.1, help="forward speed [m/s]")
    parser.add_argument("--turn-rate", type=float, default=0.0, help="yaw rate [rad/s]")
    parser.add_argument("--duration", type=float, default=10.0, help="simulated time [s]")
    parser.add_argument("--seed", type=int, default=0, help="perturbation seed")
    parser.add_argument("--stand-time", type=float, default=1.0, help="zero command first [s]")
    parser.add_argument("--push-force", type=float, default=40.0, help="push on the waist [N]")
    parser.add_argument("--push-duration", type=float, default=0.1, help="push duration [s]")
    parser.add_argument(
        "--robot", choices=ROBOTS, default="hrp2_like", help="the robot model (g1: extra [g1])"
    )
    parser.add_argument("--json", type=Path, required=True, help="where to write the metrics")
    parser.add_argument("--plot", type=Path, default=None, help="directory for PNG plots")
    parser.add_argument("--video", type=str, default=None, help="video file (.gif or .mp4)")
    args = parser.parse_args(argv)
    try:
        result = run_walk(
            args.speed,
            args.turn_rate,
            args.duration,
            args.seed,
            stand_time=args.stand_time,
            push_force=args.push_force,
            push_duration=args.push_duration,
            record=args.plot is not None,
            video=args.video,
            robot=args.robot,
        )
    except (VideoUnavailableError, G1NotInstalledError) as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    args.json.parent.mkdir(parents=True, exist_ok=True)
    args.json.write_text(json.dumps(to_jsonable(result), indent=2) + "\n")
    if args.plot is not None:
        from baselines.plots import plot_walk

        plot_walk(result, args.plot)
    summary = {k: result[k] for k in ("fell", "distance_m", "zmp_margin_min_m", "real_time_factor")}
    print(json.dumps(to_jsonable(summary)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
