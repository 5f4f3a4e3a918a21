"""MuJoCo side: scene composition (N humanoids, object, grasp welds), sensor read-out, ZMP.

* :mod:`~coop_envs.sim.scene`: :class:`SceneConfig`, :class:`Scene`;
* :mod:`~coop_envs.sim.sensors`: :class:`SensorReadout`, :class:`SensorReading`;
* :mod:`~coop_envs.sim.zmp`: :func:`zmp_from_ankle_ft`, :func:`contact_cop`.
"""

from coop_envs.sim.scene import ConfigError, Scene, SceneConfig, robot_prefix
from coop_envs.sim.sensors import SensorReading, SensorReadout
from coop_envs.sim.zmp import ZmpEstimate, contact_cop, zmp_from_ankle_ft

__all__ = [
    "ConfigError",
    "Scene",
    "SceneConfig",
    "SensorReading",
    "SensorReadout",
    "ZmpEstimate",
    "contact_cop",
    "robot_prefix",
    "zmp_from_ankle_ft",
]
