"""The physics of a batch of teams: ``mujoco.rollout`` against a plain ``mj_step`` loop.

::

    python -m coop_envs.bench_rollout [--robots 2] [--teams 32] [--periods 40] [--repeats 3]

B teams (their own models and data, as :class:`~coop_envs.envs.batch.CarryBatch` holds them)
advance ``--periods`` control periods of ``n_substeps`` physics steps each, with the controls
held as the controller would hold them over a period; three ways, each from the same states:

* ``loop``: ``mj_step`` per substep and team, the sensor data copied after each (what
  :meth:`~coop_envs.sim.sensors.SensorReadout.step_averaged` does, less its conversion);
* ``rollout, 1 thread`` and ``rollout, 2 threads``: one ``mujoco.rollout.rollout`` call per
  period for all teams, the state of each team set back into its data after the call.

It prints µs per robot and period for each, and how far team 0's rollout leaves the loop's
trajectory (``qpos`` and sensor data) over a few periods. The controls include
``eq_active`` (``control_spec=mjSTATE_USER``): the grasp welds are switched on at run time,
and a rollout without them simulates hands that hold nothing.
"""

from __future__ import annotations

import argparse
import sys
import time

import mujoco
import numpy as np
from mujoco import rollout

from coop_envs.envs.batch import CarryBatch
from coop_envs.envs.config import EnvConfig

__all__ = ["main", "measure"]

_STATE = mujoco.mjtState.mjSTATE_FULLPHYSICS
_CONTROLS = mujoco.mjtState.mjSTATE_USER


def measure(n_robots: int = 2, teams: int = 32, periods: int = 40, repeats: int = 3) -> dict:
    """Wall time per robot and period [µs] of the three ways, and the trajectory difference."""
    batch = CarryBatch(EnvConfig(n_robots=n_robots, settle_time=0.0), teams)
    batch.reset(list(range(teams)), list(range(teams)))
    models = [core.model for core in batch.cores]
    datas = [core.data for core in batch.cores]
    substeps = batch.cores[0].scene.n_substeps
    model = models[0]
    n_state = mujoco.mj_stateSize(model, _STATE)
    n_control = mujoco.mj_stateSize(model, _CONTROLS)
    start = [np.empty(n_state) for _ in range(teams)]
    for m, d, s in zip(models, datas, start, strict=True):
        mujoco.mj_getState(m, d, s, _STATE)

    def restore() -> None:
        for m, d, s in zip(models, datas, start, strict=True):
            mujoco.mj_setState(m, d, s, _STATE)
            mujoco.mj_forward(m, d)

    def loop(count: int) -> list[np.ndarray]:
        sensors = []
        for _ in range(count):
            for m, d in zip(models, datas, strict=True):
                for _ in range(substeps):
                    mujoco.mj_step(m, d)
                    sensors.append(d.sensordata.copy())
        return sensors

    def rolled(count: int, threads: int) -> list[np.ndarray]:
        scratch = [mujoco.MjData(model) for _ in range(threads)]
        state0 = np.empty((teams, n_state))
        controls = np.empty((teams, substeps, n_control))
        warmstart = np.empty((teams, model.nv))
        state = np.empty((teams, substeps, n_state))
        sensordata = np.empty((teams, substeps, model.nsensordata))
        sensors = []
        for _ in range(count):
            for b, (m, d) in enumerate(zip(models, datas, strict=True)):
                mujoco.mj_getState(m, d, state0[b], _STATE)
                mujoco.mj_getState(m, d, controls[b, 0], _CONTROLS)
                controls[b, 1:] = controls[b, 0]
                warmstart[b] = d.qacc_warmstart
            rollout.rollout(
                models,
                scratch,
                state0,
                controls,
                control_spec=_CONTROLS,
                nstep=substeps,
                initial_warmstart=warmstart,
                state=state,
                sensordata=sensordata,
                skip_checks=True,
                persistent_pool=threads > 1,
            )
            for b, (m, d) in enumerate(zip(models, datas, strict=True)):
                mujoco.mj_setState(m, d, state[b, -1], _STATE)
            sensors.extend(sensordata.reshape(-1, model.nsensordata).copy())
        return sensors

    ways = {
        "loop": lambda: loop(periods),
        "rollout, 1 thread": lambda: rolled(periods, 1),
        "rollout, 2 threads": lambda: rolled(periods, 2),
    }
    result = {}
    for name, run in ways.items():
        best = np.inf
        for _ in range(repeats):
            restore()
            t0 = time.perf_counter()
            run()
            best = min(best, time.perf_counter() - t0)
        result[name] = 1e6 * best / (teams * n_robots * periods)
    check = 8
    restore()
    loop_sensors = np.array(loop(check)).reshape(check, teams, substeps, -1)[:, 0]
    loop_qpos = datas[0].qpos.copy()
    restore()
    roll_sensors = np.array(rolled(check, 1)).reshape(check, teams, substeps, -1)[:, 0]
    result["qpos_difference"] = float(np.abs(datas[0].qpos - loop_qpos).max())
    result["sensor_difference"] = float(np.abs(roll_sensors - loop_sensors).max())
    result["periods_compared"] = check
    batch.close()
    return result


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m coop_envs.bench_rollout", description=__doc__.split("\n\n")[0]
    )
    parser.add_argument("--robots", type=int, choices=(2, 4), default=2)
    parser.add_argument("--teams", type=int, default=32)
    parser.add_argument("--periods", type=int, default=40)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args(argv)
    if min(args.teams, args.periods, args.repeats) < 1:
        parser.error("--teams, --periods and --repeats must be ≥ 1")
    r = measure(args.robots, args.teams, args.periods, args.repeats)
    loop = r["loop"]
    print(f"{args.robots} humanoids, B = {args.teams}: µs per robot and control period")
    for name in ("loop", "rollout, 1 thread", "rollout, 2 threads"):
        print(f"  {name:20s} {r[name]:8.1f}  ({r[name] / loop:.2f}× the loop)")
    print(
        f"team 0 after {r['periods_compared']} periods, rollout against the loop: "
        f"max |Δqpos| {r['qpos_difference']:.2g}, max |Δsensordata| {r['sensor_difference']:.2g}"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
