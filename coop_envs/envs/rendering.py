"""Rendering of the carrying scene: ``"rgb_array"`` (offscreen) and ``"human"`` (viewer window).

Offscreen rendering needs an OpenGL backend chosen before mujoco is imported
(``MUJOCO_GL=egl`` with ``libegl1``, or ``MUJOCO_GL=osmesa`` with ``libosmesa6``). The camera
follows the object. The scene is compiled once per environment (a reset changes the drawn
mass in place), so the renderer and the ``"human"`` viewer stay open across resets.
"""

from __future__ import annotations

import mujoco
import numpy as np

__all__ = ["Renderer"]


class Renderer:
    """Renders a :class:`~coop_envs.envs.core.CarryCore` in the configured ``render_mode``."""

    def __init__(self, config) -> None:
        self.mode = config.render_mode
        self.width, self.height = config.render_width, config.render_height
        self._renderer = None
        self._viewer = None
        self._model = None
        self.camera = mujoco.MjvCamera()
        self.camera.distance = 3.0
        self.camera.azimuth = 135.0
        self.camera.elevation = -15.0

    def reset(self, core) -> None:
        """Bind to ``core``'s model (a different model, e.g. another core's: drop the old one)."""
        if core.model is not self._model:
            self.close()
            self._model = core.model

    def render(self, core) -> np.ndarray | None:
        """An (H, W, 3) uint8 frame in ``"rgb_array"`` mode; None in ``"human"`` mode."""
        self.reset(core)
        self.camera.lookat[:] = core.data.xpos[core.object_body]
        if self.mode == "rgb_array":
            if self._renderer is None:
                self._renderer = mujoco.Renderer(core.model, height=self.height, width=self.width)
            self._renderer.update_scene(core.data, self.camera)
            return self._renderer.render().copy()
        if self._viewer is None:
            from mujoco import viewer

            self._viewer = viewer.launch_passive(core.model, core.data)
        self._viewer.sync()
        return None

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
        if self._viewer is not None:
            self._viewer.close()
            self._viewer = None
