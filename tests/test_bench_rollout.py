"""coop_envs.bench_rollout: the rollout it times simulates what the loop simulates."""

from coop_envs import bench_rollout


def test_the_rollout_follows_the_loop_and_every_way_is_timed():
    r = bench_rollout.measure(2, teams=2, periods=1, repeats=1)
    # with the welds' eq_active left out of the controls the hands let go: 7 mm in 8 periods
    assert r["qpos_difference"] < 1e-9 and r["sensor_difference"] < 1e-6
    assert all(r[name] > 0 for name in ("loop", "rollout, 1 thread", "rollout, 2 threads"))
