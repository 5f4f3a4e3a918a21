"""coop_envs: humanoid robots grasping one object and carrying it together.

Layers (see ``DESIGN.md``): :mod:`coop_envs.spatial` (rigid-body algebra),
:mod:`coop_envs.grasp` (multifinger grasp analysis, §6.2), :mod:`coop_envs.cooperation`
(multi-arm statics and hybrid position/force control, §6.3), :mod:`coop_envs.walking`
(ZMP preview control and footstep planning, §6.4.1), :mod:`coop_envs.robot` (the humanoid
model and whole-body IK, §6.4.2) and :mod:`coop_envs.sim` (the MuJoCo scene).
"""

__version__ = "0.1.0"
