"""A HOAP-2-class humanoid shakes a box held by friction alone (§6.5, Fig. 6.33):
``python -m baselines.shake``.

::

    python -m baselines.shake --squeeze 10 --seed S --json PATH --plot DIR [--video PATH] \
        [--dynamics full|reduced]

The run (:func:`coop_envs.dualarm.episode.run_shake`): the palms squeeze the box on its support,
lift it 2 cm, the support drops away, then the box is shaken along x, y and z and rotated about
x, y and z (:class:`~coop_envs.dualarm.trajectory.ShakeTrajectory`). ``--seed`` draws the real
mass (× U(0.9, 1.1)) and palm friction (× U(0.8, 1.2)), which the controller does not know.
The JSON holds the metrics of :func:`~coop_envs.dualarm.episode.summarise` (``dropped``,
``not_lifted``, ``fell``, ``slip_max_m``, ``slip_rotation_max_rad``, ``cone_margin_min_N``,
object errors, CoM error, ZMP margin, controller cost) and the configuration; ``--plot`` writes
the Fig. 6.33-style figure. Exit status 1 when the run ended early (a drop, a box not lifted,
a fall, an instability or a QP failure).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import sys
from pathlib import Path

from coop_envs.dualarm.episode import EpisodeConfig, run_shake
from coop_envs.dualarm.scene import ShakeSceneConfig
from coop_envs.dualarm.trajectory import ShakeTrajectory

__all__ = ["main", "parse_args"]


def _nonnegative(text: str) -> float:
    value = float(text)
    if not (math.isfinite(value) and value >= 0):
        raise argparse.ArgumentTypeError(f"must be a finite number ≥ 0, got {text}")
    return value


def parse_args(argv=None) -> argparse.Namespace:
    """The command line of the module doc."""
    parser = argparse.ArgumentParser(
        prog="python -m baselines.shake", description=__doc__.split("\n")[0]
    )
    parser.add_argument("--squeeze", type=_nonnegative, default=10.0, help="squeeze setpoint [N]")
    parser.add_argument("--seed", type=int, default=0, help="mass and friction draw")
    parser.add_argument("--dynamics", choices=("full", "reduced"), default="full")
    parser.add_argument("--json", type=Path, default=None, help="write the metrics here")
    parser.add_argument("--plot", type=Path, default=None, help="write the figure in this folder")
    parser.add_argument("--video", type=Path, default=None, help="GIF or MP4 (needs MUJOCO_GL)")
    parser.add_argument("--amplitude", type=_nonnegative, default=0.02, help="shake [m]")
    parser.add_argument("--frequency", type=_nonnegative, default=2.5, help="shake [Hz]")
    parser.add_argument("--angle", type=_nonnegative, default=0.35, help="rotation [rad]")
    parser.add_argument("--angular-frequency", type=_nonnegative, default=2.0, help="[Hz]")
    parser.add_argument("--shake-duration", type=_nonnegative, default=1.2, help="each [s]")
    parser.add_argument("--n-substeps", type=int, default=2, help="physics steps per period")
    parser.add_argument("--stop-after", type=_nonnegative, default=None, help="end early [s]")
    return parser.parse_args(argv)


def main(argv=None) -> int:
    """Run one shake; print and write the metrics. Exit status 1 when it ended early."""
    args = parse_args(argv)
    config = EpisodeConfig(
        seed=args.seed,
        squeeze=args.squeeze,
        reduced=args.dynamics == "reduced",
        trajectory=ShakeTrajectory(
            (0.0, 0.0, 0.0),
            amplitude=args.amplitude,
            frequency=args.frequency,
            angle=args.angle,
            angular_frequency=args.angular_frequency,
            shake_duration=args.shake_duration,
        ),
        scene=ShakeSceneConfig(n_substeps=args.n_substeps),
    )
    frames, on_period = [], None
    if args.video is not None:
        from baselines.video import make_renderer, render_frame, write_video

        renderer = None
        every = max(1, round(1 / 30 / config.scene.control_period))

        def on_period(episode, record):
            nonlocal renderer
            if renderer is None:
                renderer = make_renderer(episode.scene.model)
            if len(frames) * every <= round(record.t / episode.dt):
                frames.append(render_frame(renderer, episode.data, episode.scene.object_body))

    metrics, records = run_shake(config, on_period, args.stop_after)
    metrics["trajectory"] = {
        k: v for k, v in dataclasses.asdict(config.trajectory).items() if k != "position0"
    }
    metrics["command"] = "python -m baselines.shake " + " ".join(
        sys.argv[1:] if argv is None else argv
    )
    text = json.dumps(metrics, indent=2)
    print(text)
    if args.json is not None:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(text + "\n")
    if args.plot is not None:
        title = (
            f"seed {args.seed}, squeeze {args.squeeze:g} N, {args.dynamics} dynamics: "
            f"{metrics['end_reason'] or 'completed'}"
        )
        from baselines.shake_plots import plot_shake

        plot_shake(records, args.plot, title)
    if args.video is not None:
        from baselines.video import write_video

        write_video(str(args.video), frames, 30.0)
    return 1 if metrics["end_reason"] is not None else 0


if __name__ == "__main__":
    raise SystemExit(main())
