"""Offscreen video of the baseline runs: a renderer, a camera that follows a body, GIF or MP4.

Offscreen rendering needs an OpenGL backend that mujoco chooses when it is first imported, from
``MUJOCO_GL``: ``egl`` (``libegl1``) or ``osmesa`` (``libosmesa6``). Setting the variable
later has no effect on this process, so an entry point that renders must set it before anything
imports mujoco (``python -m baselines.walk`` defaults it to ``egl``). :func:`make_renderer`
checks the backend and tries a context in a child process first, and raises
:class:`VideoUnavailableError` with what to do instead of crashing.

Used by :mod:`baselines.walk`, :mod:`baselines.evaluate` and :mod:`training.evaluate`.
"""

from __future__ import annotations

import os
import subprocess
import sys

import mujoco
import numpy as np

__all__ = [
    "VideoUnavailableError",
    "gl_backend",
    "make_renderer",
    "probe_gl",
    "render_frame",
    "write_video",
]


class VideoUnavailableError(RuntimeError):
    """No OpenGL backend for offscreen rendering (MUJOCO_GL=egl or osmesa)."""


def gl_backend() -> str:
    """The OpenGL backend this process's mujoco chose at import (from MUJOCO_GL then)."""
    try:
        from mujoco.rendering.classic import gl_context
    except ImportError:
        return ""
    return str(getattr(gl_context, "_MUJOCO_GL", ""))


def probe_gl(backend: str) -> str | None:
    """None if an offscreen context of ``backend`` opens in a child process, else its error.

    A failed context creation can abort the process that tries it, so it is tried apart first.
    """
    code = (
        "import mujoco; r = mujoco.Renderer(mujoco.MjModel.from_xml_string('<mujoco/>'), 8, 8); "
        "r.render(); r.close()"
    )
    env = {**os.environ, "MUJOCO_GL": backend}
    try:
        done = subprocess.run(
            [sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=60
        )
    except subprocess.TimeoutExpired:
        return "the probe timed out"
    if done.returncode == 0:
        return None
    lines = (done.stderr or done.stdout).strip().splitlines()
    return lines[-1] if lines else f"exit status {done.returncode}"


def make_renderer(model: mujoco.MjModel) -> mujoco.Renderer:
    """A 640 × 480 offscreen renderer of ``model``.

    Raises:
        VideoUnavailableError: mujoco was imported without an offscreen backend, or the
            backend's library cannot open a context here.
    """
    backend = gl_backend()
    if backend not in ("egl", "osmesa"):
        raise VideoUnavailableError(
            f"offscreen rendering needs MUJOCO_GL=egl or MUJOCO_GL=osmesa when mujoco is imported "
            f"(this process has {backend or 'the default, glfw'!r}); set it in the environment "
            "before starting Python, or drop --video"
        )
    problem = probe_gl(backend)
    if problem is not None:
        raise VideoUnavailableError(
            f"offscreen rendering with MUJOCO_GL={backend} is unavailable ({problem}); install "
            "that library, try MUJOCO_GL=egl or MUJOCO_GL=osmesa, or drop --video"
        )
    return mujoco.Renderer(model, height=480, width=640)


def render_frame(renderer: mujoco.Renderer, data: mujoco.MjData, body: int) -> np.ndarray:
    """One (H, W, 3) uint8 frame, the camera 3 m from ``body`` (azimuth 135°, elevation −15°)."""
    camera = mujoco.MjvCamera()
    camera.lookat[:] = data.xpos[body]
    camera.distance = 3.0
    camera.azimuth = 135.0
    camera.elevation = -15.0
    renderer.update_scene(data, camera)
    return renderer.render().copy()


def write_video(path: str, frames: list, fps: float) -> None:
    """Frames to ``path``: an animated GIF (matplotlib's Pillow writer), or MP4 with ffmpeg.

    ``frames`` are (H, W, 3) images; with none, nothing is written.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.animation as animation
    import matplotlib.pyplot as plt

    if not frames:
        return
    height, width = frames[0].shape[:2]
    fig = plt.figure(figsize=(width / 100, height / 100), dpi=100)
    ax = fig.add_axes([0, 0, 1, 1])
    ax.axis("off")
    image = ax.imshow(frames[0])

    def update(i):
        image.set_data(frames[i])
        return (image,)

    anim = animation.FuncAnimation(fig, update, frames=len(frames), blit=True)
    writer = (
        animation.FFMpegWriter(fps=fps)
        if path.endswith(".mp4") and animation.writers.is_available("ffmpeg")
        else animation.PillowWriter(fps=fps)
    )
    anim.save(path, writer=writer)
    plt.close(fig)
