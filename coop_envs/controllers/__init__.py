"""Controllers of one or several humanoids (layer 4 of docs/design.md).

* :mod:`~coop_envs.controllers.walking`: the per-robot closed-loop walking controller (footstep
  planner, ZMP preview control, whole-body IK (6.89), inverse-dynamics torque feed-forward, DCM
  feedback and foot damping control), reading only the robot's own sensors;
* :mod:`~coop_envs.controllers.symmetry`, :mod:`~coop_envs.controllers.leader_follower` and
  :mod:`~coop_envs.controllers.carry`: the cooperative controllers of the team (§6.3.6, §6.4).

Submodules are imported on demand (no eager imports here), so that importing one controller does
not pull in the others.
"""
