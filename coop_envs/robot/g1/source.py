"""Where the G1's URDF and meshes are: the installed ``example-robot-data`` package.

Nothing of the G1 is copied into this repository. ``pip install 'coop-envs[g1]'`` installs
``example-robot-data`` (BSD-3, ≥ 5.0.0: the first release with the G1; about 130 MB of
meshes for many robots), a cmeel data wheel: since 4.4.0 it ships no Python module, only files
under ``<site-packages>/cmeel.prefix/share/example-robot-data/robots/`` (the loaders, with
``example_robot_data.getModelPath``, moved to the separate ``example-robot-data-loaders``,
which pins one data release and needs nothing here). The installer's record of that wheel
(:func:`importlib.metadata.distribution`) says where its files went, which holds for any
installation prefix.

The URDF names its meshes ``package://example-robot-data/robots/g1_description/meshes/*.STL``;
:func:`mesh_dir` is that folder on disk. Pinocchio needs no meshes for kinematics and dynamics.
"""

from __future__ import annotations

from importlib import metadata
from pathlib import Path

from coop_envs.robot.g1.constants import URDF_SUBPATH

__all__ = [
    "DISTRIBUTION",
    "INSTALL_HINT",
    "G1NotInstalledError",
    "installed",
    "mesh_dir",
    "urdf_path",
]

DISTRIBUTION = "example-robot-data"
INSTALL_HINT = "pip install 'coop-envs[g1]'"
_ROBOTS_DIR = "cmeel.prefix/share/example-robot-data/robots"


class G1NotInstalledError(ModuleNotFoundError):
    """The package that ships the G1's URDF and meshes is missing (or too old)."""


def urdf_path() -> Path:
    """Absolute path of the installed ``g1_29dof_rev_1_0.urdf``.

    Raises:
        G1NotInstalledError: ``example-robot-data`` is not installed, or is a release without
            the G1 (< 5.0.0); the message names the extra to install.
    """
    try:
        dist = metadata.distribution(DISTRIBUTION)
    except metadata.PackageNotFoundError:
        raise G1NotInstalledError(
            f"the Unitree G1 model needs the package {DISTRIBUTION!r} (its URDF and meshes), "
            f"which is not installed: {INSTALL_HINT}"
        ) from None
    path = Path(dist.locate_file(f"{_ROBOTS_DIR}/{URDF_SUBPATH}")).resolve()
    if not path.is_file():
        raise G1NotInstalledError(
            f"{DISTRIBUTION} {dist.version} is installed but has no {URDF_SUBPATH} (the G1 "
            f"arrived in 5.0.0; looked for {path}): {INSTALL_HINT}"
        )
    return path


def mesh_dir() -> Path:
    """The folder of the G1's STL meshes (``g1_description/meshes``)."""
    return urdf_path().parent.parent / "meshes"


def installed() -> bool:
    """Whether the G1's files are installed (:func:`urdf_path` finds them)."""
    try:
        urdf_path()
    except G1NotInstalledError:
        return False
    return True
