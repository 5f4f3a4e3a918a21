"""The humanoid robot: parameter sets, the generated MJCF, names, and the Pinocchio wrapper.

* :mod:`~coop_envs.robot.params`: ``HRP2_PARAMS``, ``HOAP2_PARAMS`` (frozen dataclasses);
* :mod:`~coop_envs.robot.mjcf`: MJCF generation; the shipped files are ``assets/*.xml``;
* :mod:`~coop_envs.robot.constants`: joint, site, sensor and actuator names;
* :mod:`~coop_envs.robot.model`: :class:`HumanoidModel` (Pinocchio FK, Jacobians, CoM, ID);
* :mod:`~coop_envs.robot.ik`: whole-body IK (6.89).
"""

from importlib import import_module

__all__ = ["HOAP2_PARAMS", "HRP2_PARAMS", "HumanoidModel", "HumanoidParams", "asset_path"]

_HOME = {
    "HOAP2_PARAMS": "params",
    "HRP2_PARAMS": "params",
    "HumanoidParams": "params",
    "HumanoidModel": "model",
    "asset_path": "mjcf",
}


def __getattr__(name: str):
    # Lazy, so that ``python -m coop_envs.robot.mjcf`` does not import mjcf twice.
    if name in _HOME:
        return getattr(import_module(f"coop_envs.robot.{_HOME[name]}"), name)
    raise AttributeError(f"module 'coop_envs.robot' has no attribute {name!r}")
