"""Dual-arm dynamic object manipulation (§6.5): one HOAP-2-class humanoid shakes a box that it
holds between two flat palms by friction alone.

Modules, one job each (design, parameters and results: ``docs/dualarm.md``):

* :mod:`~coop_envs.dualarm.posture`: the grasp posture (arm IK on the robot's Pinocchio model);
* :mod:`~coop_envs.dualarm.scene`: the MjSpec scene (torque motors only, palm plates, box,
  lowering support), its randomisation and ground-truth read-outs;
* :mod:`~coop_envs.dualarm.cone`: contact wrench cones of rectangular contacts and margins;
* :mod:`~coop_envs.dualarm.object_model`: the grasp map and the object dynamics (6.91)–(6.92);
* :mod:`~coop_envs.dualarm.trajectory`: the shake of Fig. 6.33 and its (6.93) reference;
* :mod:`~coop_envs.dualarm.wrench_qp`: hand and foot wrench distribution under the cones;
* :mod:`~coop_envs.dualarm.controller`: the torque-level whole-body motion/force controller;
* :mod:`~coop_envs.dualarm.episode`: one simulated shake with its metrics;
* :mod:`~coop_envs.dualarm.env`: the Gymnasium environment ``coop_envs/DualArmShake-v0``.
"""
