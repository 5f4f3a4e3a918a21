"""coop_envs: humanoid robots grasping one object and carrying it together.

Layers (see ``docs/design.md``): :mod:`coop_envs.spatial` (rigid-body algebra),
:mod:`coop_envs.grasp` (multifinger grasp analysis, §6.2), :mod:`coop_envs.cooperation`
(multi-arm statics and hybrid position/force control, §6.3), :mod:`coop_envs.walking`
(ZMP preview control and footstep planning, §6.4.1), :mod:`coop_envs.robot` (the humanoid
model and whole-body IK, §6.4.2) and :mod:`coop_envs.sim` (the MuJoCo scene).
"""

__version__ = "0.1.0"


def _register() -> None:
    """Register the Gymnasium ids by entry-point string (nothing heavy is imported here)."""
    try:
        import gymnasium
    except ImportError:  # pragma: no cover - gymnasium is a dependency
        return
    for env_id, n_robots in (("coop_envs/CoopCarry-v1", 2), ("coop_envs/CoopCarry4-v1", 4)):
        if env_id not in gymnasium.registry:
            gymnasium.register(
                id=env_id,
                entry_point="coop_envs.envs.gym_env:CoopCarryEnv",
                vector_entry_point="coop_envs.envs.vector_env:CoopCarryVectorEnv",
                kwargs={"n_robots": n_robots},
                disable_env_checker=False,
            )
    # carry_v2 (coop_envs.carry_v2): the same entry points under EnvConfig.version = 2
    for env_id, n_robots in (("coop_envs/CoopCarry-v2", 2), ("coop_envs/CoopCarry4-v2", 4)):
        if env_id not in gymnasium.registry:
            gymnasium.register(
                id=env_id,
                entry_point="coop_envs.envs.gym_env:CoopCarryEnv",
                vector_entry_point="coop_envs.envs.vector_env:CoopCarryVectorEnv",
                kwargs={"n_robots": n_robots, "version": 2},
                disable_env_checker=False,
            )
    if "coop_envs/DualArmShake-v0" not in gymnasium.registry:
        gymnasium.register(
            id="coop_envs/DualArmShake-v0",
            entry_point="coop_envs.dualarm.env:DualArmShakeEnv",
            disable_env_checker=False,
        )


_register()
