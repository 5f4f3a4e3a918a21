"""Object reference paths: geometry, finite-difference velocities, continuity, errors."""

import math

import numpy as np
import pytest

from coop_envs.cooperation.path import (
    ArcPath,
    PathError,
    StraightPath,
    WaypointPath,
    parse_waypoints,
)


def _finite_difference(path, t, h=1e-5):
    a, b = path.pose(t - h), path.pose(t + h)
    d = (b - a) / (2 * h)
    d[2] = math.remainder(b[2] - a[2], 2 * math.pi) / (2 * h)
    return d


def test_straight_path_holds_still_then_moves_at_speed():
    path = StraightPath(speed=0.1, start_time=2.0)
    np.testing.assert_array_equal(path.pose(1.0), [0, 0, 0])
    np.testing.assert_allclose(path.pose(4.0), [0.2, 0, 0])
    np.testing.assert_array_equal(path.velocity(3.0), [0.1, 0, 0])
    assert path.describe() == {
        "kind": "straight",
        "speed_m_s": 0.1,
        "start_time_s": 2.0,
        "start_ramp_s": 0.0,
    }


@pytest.mark.parametrize("radius", [3.0, -2.0])
def test_arc_stays_on_its_circle_and_turns_at_v_over_r(radius):
    path = ArcPath(speed=0.2, start_time=0.0, radius=radius)
    centre = np.array([0.0, radius])
    for t in (1.0, 7.5, 20.0):
        pose = path.pose(t)
        assert np.hypot(*(pose[:2] - centre)) == pytest.approx(abs(radius), abs=1e-12)
        assert pose[2] == pytest.approx(0.2 * t / radius)
        np.testing.assert_allclose(path.velocity(t), _finite_difference(path, t), atol=1e-8)
    assert (path.pose(5.0)[1] > 0) == (radius > 0)  # positive turns left


def test_waypoints_are_passed_with_their_headings_at_constant_speed():
    points = parse_waypoints("1,0,0; 2,1,1.5707963267948966; 2,2.5,1.5707963267948966")
    path = WaypointPath(speed=0.1, start_time=0.0, waypoints=tuple(map(tuple, points)))
    s_at = path.waypoint_travel
    for k, s in enumerate(s_at):
        pose = path.pose(s / 0.1)
        np.testing.assert_allclose(pose[:2], points[k, :2], atol=1e-9)
        assert math.remainder(pose[2] - points[k, 2], 2 * math.pi) == pytest.approx(0, abs=1e-9)
    for t in np.linspace(0.3, path.length / 0.1 - 0.3, 23):
        v = path.velocity(t)
        assert np.hypot(*v[:2]) == pytest.approx(0.1, rel=1e-9)
        np.testing.assert_allclose(v, _finite_difference(path, t, 1e-4), atol=2e-3)
    joins = [s / 0.1 for s in s_at[:-1]]
    for t in joins:  # heading and direction continuous through each join
        before, after = path.pose(t - 1e-6), path.pose(t + 1e-6)
        assert abs(math.remainder(after[2] - before[2], 2 * math.pi)) < 1e-4
    np.testing.assert_array_equal(path.velocity(path.length / 0.1 + 1.0), [0, 0, 0])


def test_bad_paths_say_what_is_valid():
    with pytest.raises(PathError, match=r"\|R\| ≥ 0.5 m"):
        ArcPath(radius=0.1)
    with pytest.raises(PathError, match=r"speed must be a finite number with \|v\| ≤ 0.5 m/s"):
        StraightPath(speed=1.0)
    with pytest.raises(PathError, match="waypoint 1 '2,x,0' must be three finite numbers"):
        parse_waypoints("1,0,0;2,x,0")
    with pytest.raises(PathError, match="at least 1 mm apart"):
        WaypointPath(waypoints=((0.0, 0.0, 0.0),))
    with pytest.raises(
        PathError, match=r"start_ramp must be a finite number of seconds in \[0, 10\]"
    ):
        StraightPath(start_ramp=-0.5)


def test_a_zero_start_ramp_is_the_speed_step():
    step, zero = (
        StraightPath(speed=-0.1, start_time=2.0),
        StraightPath(speed=-0.1, start_time=2.0, start_ramp=0.0),
    )
    for t in (0.0, 2.0, 2.0 + 1e-9, 3.7, 12.0):
        assert zero.travel(t) == -0.1 * max(0.0, t - 2.0)
        assert zero.speed_at(t) == (-0.1 if t >= 2.0 else 0.0)
        np.testing.assert_array_equal(zero.pose(t), step.pose(t))


@pytest.mark.parametrize(
    "path",
    [
        StraightPath(speed=0.1, start_time=2.0, start_ramp=1.0),
        ArcPath(speed=0.2, start_time=1.0, radius=-2.0, start_ramp=0.5),
        WaypointPath(speed=0.1, start_time=0.5, waypoints=((1.0, 0.5, 0.7),), start_ramp=2.0),
    ],
)
def test_the_start_ramp_is_smooth_and_reaches_the_speed(path):
    v, t0, ramp = path.speed, path.start_time, path.start_ramp
    # speed and acceleration continuous: 0 before, a smoothstep, v after; |a| ≤ 1.5 v / T
    assert path.speed_at(t0) == 0.0
    assert path.speed_at(t0 + 0.5 * ramp) == pytest.approx(0.5 * v, rel=1e-12)
    assert path.speed_at(t0 + ramp) == v
    times = np.linspace(t0 - 0.2, t0 + ramp + 0.2, 401)
    speeds = np.array([path.speed_at(t) for t in times])
    acceleration = np.diff(speeds) / np.diff(times)
    assert np.abs(acceleration).max() <= 1.5 * abs(v) / ramp * (1 + 1e-3)
    assert np.abs(np.diff(acceleration)).max() < 0.05 * 1.5 * abs(v) / ramp  # no jump
    # the arc length integrates the speed; the ramp costs v·T/2 of travel
    for t in (t0 + 0.3 * ramp, t0 + ramp, t0 + ramp + 1.0):
        h = 1e-6
        fd = (path.travel(t + h) - path.travel(t - h)) / (2 * h)
        assert fd == pytest.approx(path.speed_at(t), rel=1e-6, abs=1e-12)
    assert path.travel(t0 + ramp) == pytest.approx(0.5 * v * ramp, rel=1e-12)
    assert path.travel(t0 + ramp + 1.0) == pytest.approx(v * (1.0 + 0.5 * ramp), rel=1e-12)
    # the pose's time derivative is the velocity, through the ramp too
    for t in np.linspace(t0 + 0.05 * ramp, t0 + ramp + 0.5, 9):
        np.testing.assert_allclose(path.velocity(t), _finite_difference(path, t, 1e-5), atol=1e-5)
    assert path.describe()["start_ramp_s"] == ramp
