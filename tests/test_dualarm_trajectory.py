"""The Fig. 6.33 reference: C² and consistent by finite differences."""

import numpy as np
import pytest

from coop_envs.dualarm.trajectory import ShakeTrajectory
from coop_envs.spatial import so3_log


@pytest.mark.parametrize("t", [0.5, 1.3, 1.9, 3.4, 5.0, 6.9, 7.7, 8.6, 10.1])
def test_twist_and_acceleration_are_the_derivatives(t):
    traj = ShakeTrajectory((0.1, 0.0, 0.3), shake_duration=1.2)
    h = 1e-6
    a, b = traj.sample(t - h), traj.sample(t + h)
    mid = traj.sample(t)
    assert np.allclose((b.position - a.position) / (2 * h), mid.twist[:3], atol=1e-5)
    omega = so3_log(b.rotation @ a.rotation.T) / (2 * h)
    assert np.allclose(omega, mid.twist[3:], atol=1e-5)
    assert np.allclose((b.twist - a.twist) / (2 * h), mid.acceleration, atol=1e-3)


def test_phases_follow_the_chapter_order():
    traj = ShakeTrajectory((0.0, 0.0, 0.0))
    names = [name for name, _, _ in traj.segments()]
    assert names == [
        "grasp",
        "lift",
        "hold",
        "shake_x",
        "shake_y",
        "shake_z",
        "rotate_x",
        "rotate_y",
        "rotate_z",
    ]
    assert traj.sample(traj.duration + 0.1).phase == "done"


def test_bad_times_are_refused():
    with pytest.raises(ValueError, match="need 0 < t_grasp < t_lift < t_shake"):
        ShakeTrajectory((0.0, 0.0, 0.0), t_lift=0.1)
