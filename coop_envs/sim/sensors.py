"""Sensor read-out of a :class:`~coop_envs.sim.scene.Scene`: per-robot arrays, one gather each.

All sensor addresses are resolved once at construction; :meth:`SensorReadout.read` is a handful
of fancy-indexed gathers and einsums over all robots at once (no per-robot or per-joint loops).
:meth:`SensorReadout.average` computes the same read-outs from the ``sensordata`` of recorded
substeps alone (``mujoco.rollout`` records it; :mod:`coop_envs.sim.physics`): the scene's
frame-axis sensors carry the F/T sites' orientations.

F/T sign conventions (wrench ``[f; m]``, in the F/T site frame, at the site origin):

* MuJoCo's ``force``/``torque`` sensors on a site of body b report the wrench the *parent* of b
  exerts on b (the inner link on the foot or hand). A real F/T sensor between the ankle-roll
  link and the foot reports, by our convention, the opposite: the wrench the **foot exerts on the
  leg** (the hand on the arm). That is ``ankle_wrench`` / ``wrist_wrench`` here. Standing
  still, ``ankle_wrench`` has f_z > 0: the weight of everything above the sensor.
* ``ground_wrench``: the wrench the ground exerts on the foot, ``ankle_wrench − G_foot`` with
  ``G_foot`` the foot's gravity wrench at the sensor (exact in statics; the foot's inertial
  wrench is neglected, as on the real robot). This is what the ZMP uses.
* ``hand_wrench``: the wrench the hand exerts on the grasped object, ``G_hand − wrist_wrench``,
  moved to the grasp frame {H} and expressed in it (the F_Hj of (6.38)). Holding a mass m
  still, its f along −g (in {W}) is m g.
"""

from __future__ import annotations

import hashlib
from typing import NamedTuple

import mujoco
import numpy as np

from coop_envs.robot import names as C
from coop_envs.sim.scene import FRAME_AXES, Scene, frame_axis_sensor
from coop_envs.sim.zmp import ZmpEstimate, zmp_from_ankle_ft
from coop_envs.spatial import skew

__all__ = ["SensorReading", "SensorReadout"]


class SensorReading(NamedTuple):
    """One read-out; the leading axis is the robot, the second (where 2) right then left."""

    joint_pos: np.ndarray  # (n, joints) [rad], the robot's actuated order (RobotSpec)
    joint_vel: np.ndarray  # (n, joints) [rad/s]
    imu_quat: np.ndarray  # (n, 4) waist orientation in {W}, w-x-y-z
    imu_gyro: np.ndarray  # (n, 3) angular velocity in the IMU frame [rad/s]
    imu_acc: np.ndarray  # (n, 3) specific force in the IMU frame [m/s²] (+g up when still)
    ankle_wrench: np.ndarray  # (n, 2, 6) foot on leg, F/T frame [N, N·m]
    wrist_wrench: np.ndarray  # (n, 2, 6) hand on arm, F/T frame
    ground_wrench: np.ndarray  # (n, 2, 6) ground on foot at the ankle F/T site, F/T frame
    hand_wrench: np.ndarray  # (n, 2, 6) hand on object at the grasp frame, in {H}


def _sensor_adr(model: mujoco.MjModel, name: str) -> np.ndarray:
    sensor = model.sensor(name)
    return np.arange(sensor.adr[0], sensor.adr[0] + sensor.dim[0])


class SensorReadout:
    """Precomputed sensor addresses and payload data for all robots of ``scene``.

    Attributes:
        fingerprint: a digest (bytes) of the sensor addresses and payload constants: equal for
            the read-outs of the teams of one configuration (their object masses may differ),
            so that one read-out's :meth:`average` computes the others' too.
        from_sensordata: whether :meth:`average` can compute read-outs from recorded
            ``sensordata`` alone: the model has the frame-axis sensors on the F/T sites that
            :class:`~coop_envs.sim.scene.Scene` adds (another scene reads with :meth:`read` and
            :meth:`step_averaged`).
        nsensordata: the model's ``sensordata`` length.
    """

    def __init__(self, scene: Scene) -> None:
        m = scene.model
        self.model = m
        prefixes = [r.prefix for r in scene.robots]

        def block(names_of) -> np.ndarray:
            return np.stack(
                [np.concatenate([_sensor_adr(m, p + n) for n in names_of]) for p in prefixes]
            )

        joints = scene.robot_spec.actuated_joints
        self._joint_pos = block([C.encoder_position_sensor(j) for j in joints])  # (n, joints)
        self._joint_vel = block([C.encoder_velocity_sensor(j) for j in joints])
        self._imu_quat = block([C.IMU_QUAT_SENSOR])  # (n, 4)
        self._imu_gyro = block([C.IMU_GYRO_SENSOR])
        self._imu_acc = block([C.IMU_ACC_SENSOR])

        def wrench_block(sites) -> np.ndarray:
            per_robot = []
            for p in prefixes:
                per_robot.append(
                    [
                        np.concatenate(
                            [
                                _sensor_adr(m, p + C.force_sensor(s)),
                                _sensor_adr(m, p + C.torque_sensor(s)),
                            ]
                        )
                        for s in sites
                    ]
                )
            return np.array(per_robot)  # (n, 2, 6)

        self._ankle = wrench_block([C.ANKLE_FT_SITES[s] for s in C.SIDES])
        self._wrist = wrench_block([C.WRIST_FT_SITES[s] for s in C.SIDES])
        self.ankle_sites = np.stack([r.ankle_ft_sites for r in scene.robots])  # (n, 2)
        self.wrist_sites = np.stack([r.wrist_ft_sites for r in scene.robots])
        feet = np.stack([r.foot_bodies for r in scene.robots])
        hands = np.stack([r.hand_bodies for r in scene.robots])
        self.gravity = m.opt.gravity.copy()
        # the F/T sites sit at their body's origin with the body's axes (checked here), so the
        # payload CoM in the site frame is the body's ipos
        for sites, bodies in ((self.ankle_sites, feet), (self.wrist_sites, hands)):
            if not (
                np.allclose(m.site_pos[sites], 0) and np.allclose(m.site_quat[sites], [1, 0, 0, 0])
            ):
                raise ValueError("F/T sites must be at their body's origin with the body's axes")
            if np.any(m.site_bodyid[sites] != bodies):
                raise ValueError("F/T sites must be on the foot and hand bodies")
        self.min_normal_force = 0.01 * float(
            m.body_subtreemass[scene.robots[0].waist_body] * np.linalg.norm(self.gravity)
        )
        self.foot_mass = m.body_mass[feet]  # (n, 2) [kg]
        self.foot_com = m.body_ipos[feet]  # (n, 2, 3) in the F/T frame [m]
        self.hand_mass = m.body_mass[hands]
        self.hand_com = m.body_ipos[hands]
        # grasp frame {H} in the hand frame (= the wrist F/T frame): constant per hand
        grasp = np.stack([r.grasp_sites for r in scene.robots])
        rot = np.zeros((*grasp.shape, 9))
        for idx in np.ndindex(grasp.shape):
            mujoco.mju_quat2Mat(rot[idx], m.site_quat[grasp[idx]])
        self._grasp_rot = rot.reshape(*grasp.shape, 3, 3)  # (n, 2, 3, 3) {H} in the hand frame
        self._grasp_pos = m.site_pos[grasp]  # (n, 2, 3)
        # gravity wrench of the payload (foot, hand) at its F/T site, linear in g (site axes):
        # G g with G = [m I; m [c×]]   # (n, 4, 6, 3)
        mass = np.concatenate([self.foot_mass, self.hand_mass], axis=1)  # (n, 4)
        com = np.concatenate([self.foot_com, self.hand_com], axis=1)  # (n, 4, 3)
        self._payload_gravity = np.concatenate(
            [
                mass[..., None, None] * np.eye(3),
                mass[..., None, None] * np.stack([[skew(c) for c in row] for row in com]),
            ],
            axis=-2,
        )
        # wrench at the wrist F/T site (hand axes) → at the grasp origin in {H}:
        # [f_H; m_H] = [[Rᵀ, 0], [−Rᵀ [p×], Rᵀ]] [f; m], R, p: {H} in the hand frame  # (n, 2, 6, 6)
        to_grasp = np.zeros((*grasp.shape, 6, 6))
        for idx in np.ndindex(grasp.shape):
            rot_t = self._grasp_rot[idx].T
            to_grasp[idx][:3, :3] = rot_t
            to_grasp[idx][3:, :3] = -rot_t @ skew(self._grasp_pos[idx])
            to_grasp[idx][3:, 3:] = rot_t
        self._to_grasp = to_grasp
        self._ft = np.concatenate([self._ankle, self._wrist], axis=1)  # (n, 4, 6)
        self._ft_sites = np.concatenate([self.ankle_sites, self.wrist_sites], axis=1)  # (n, 4)
        # ankle F/T frame height above the sole d [m], (n, 2): the sole site is on the foot body
        self.ft_heights = -m.site_pos[np.stack([r.sole_sites for r in scene.robots])][
            ..., 2
        ]  # (n, 2)
        # one flat row per robot holds a whole read-out, so that the substep average is one
        # array sum: the direct channels (encoders, IMU), then the four wrench fields
        self._direct = np.concatenate(
            [self._joint_pos, self._joint_vel, self._imu_quat, self._imu_gyro, self._imu_acc],
            axis=1,
        )  # (n, 2 joints + 10)
        self._n = len(prefixes)
        self._joints = len(joints)
        self._width = self._direct.shape[1] + 4 * 12
        # what one substep copies: the sensor values read (direct channels, then the F/T) and
        # the F/T sites' orientations; the read-out is computed from them after the substeps
        self._raw_index = np.concatenate([self._direct.ravel(), self._ft.ravel()])
        self._ft_site_rows = self._ft_sites.ravel()
        # the same orientations in sensordata: the frame-axis sensors (coop_envs.sim.scene adds
        # them; a scene without them reads with read and step_averaged only) hold the columns of
        # site_xmat; (n, 4, axis, component) swapped into its row-major rows
        sites = [C.ANKLE_FT_SITES[s] for s in C.SIDES] + [C.WRIST_FT_SITES[s] for s in C.SIDES]
        names = [
            [[p + frame_axis_sensor(site, a) for a in FRAME_AXES] for site in sites]
            for p in prefixes
        ]
        if all(
            mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SENSOR, name) >= 0 for name in np.ravel(names)
        ):
            axes = [[[_sensor_adr(m, name) for name in site] for site in robot] for robot in names]
            self._rotation_index = np.array(axes).swapaxes(-1, -2).ravel()  # (4n·9,)
        else:
            self._rotation_index = np.zeros(0, dtype=int)
        self.from_sensordata = bool(len(self._rotation_index))
        self.nsensordata = m.nsensordata
        digest = hashlib.blake2b(digest_size=16)
        for array in (
            self._raw_index,
            self._rotation_index,
            self._payload_gravity,
            self._to_grasp,
            self.gravity,
        ):
            digest.update(np.ascontiguousarray(array).tobytes())
        self.fingerprint = digest.digest()

    def _raw_buffers(self, count: int) -> tuple[np.ndarray, np.ndarray]:
        """Buffers for ``count`` substeps' raw values: sensor values, site orientations."""
        return (
            np.empty((count, len(self._raw_index))),
            np.empty((count, len(self._ft_site_rows), 9)),
        )

    def _copy_raw(self, data: mujoco.MjData, values: np.ndarray, rotations: np.ndarray) -> None:
        """One substep's raw values into ``values`` (k,) and ``rotations`` (4n, 9)."""
        np.take(data.sensordata, self._raw_index, out=values)
        np.take(data.site_xmat, self._ft_site_rows, axis=0, out=rotations)

    def _fill(self, values: np.ndarray, rotations: np.ndarray) -> np.ndarray:
        """The read-outs (S, n, width) of S substeps from their raw values (S, k) and F/T site
        orientations (S, 4n, 9): the direct channels as read, the F/T wrenches with the
        payload's gravity removed and the hands' moved to the grasp frames. Each substep's row
        is what a read-out of that substep alone gives, bit for bit (the products are the
        same einsum per substep)."""
        count = len(values)
        n, d = self._n, self._direct.shape[1]
        out = np.empty((count, n, self._width))
        out[:, :, :d] = values[:, : n * d].reshape(count, n, d)
        ft = -values[:, n * d :].reshape(count, *self._ft.shape)  # foot on leg, hand on arm
        rot = rotations.reshape(count, *self._ft_sites.shape, 3, 3)
        gravity_site = np.einsum("snkji,j->snki", rot, self.gravity)  # g in the site axes
        payload = ft - np.einsum("nkij,snkj->snki", self._payload_gravity, gravity_site)
        hand = -np.einsum("nkij,snkj->snki", self._to_grasp, payload[:, :, 2:])
        out[:, :, d : d + 24] = ft.reshape(count, n, 24)
        out[:, :, d + 24 : d + 36] = payload[:, :, :2].reshape(count, n, 12)
        out[:, :, d + 36 :] = hand.reshape(count, n, 12)
        return out

    def _reading(self, rows: np.ndarray) -> SensorReading:
        """The :class:`SensorReading` whose fields are views of the flat rows (n, width)."""
        n, d = self._n, self._direct.shape[1]
        a = self._joints

        def wrench(start: int) -> np.ndarray:
            return rows[:, start : start + 12].reshape(n, 2, 6)

        return SensorReading(
            joint_pos=rows[:, :a],
            joint_vel=rows[:, a : 2 * a],
            imu_quat=rows[:, 2 * a : 2 * a + 4],
            imu_gyro=rows[:, 2 * a + 4 : 2 * a + 7],
            imu_acc=rows[:, 2 * a + 7 : d],
            ankle_wrench=wrench(d),
            wrist_wrench=wrench(d + 12),
            ground_wrench=wrench(d + 24),
            hand_wrench=wrench(d + 36),
        )

    def read(self, data: mujoco.MjData) -> SensorReading:
        """Read every sensor of every robot.

        After ``mj_step`` the sensor values belong to the state at the start of that step (MuJoCo
        evaluates sensors before integrating), one physics step behind ``data.qpos``; after
        ``mj_forward`` they match ``data.qpos``. The gravity compensation uses the current
        site orientations.
        """
        values, rotations = self._raw_buffers(1)
        self._copy_raw(data, values[0], rotations[0])
        return self._reading(self._fill(values, rotations)[0])

    def step_averaged(self, data: mujoco.MjData, n_substeps: int) -> SensorReading:
        """Advance ``n_substeps`` physics steps and return the read-out averaged over them.

        What a controller running once per control period should see: a single sample of the
        contact and F/T forces aliases badly (docs/design.md).
        """
        model = self.model
        values, rotations = self._raw_buffers(n_substeps)
        for k in range(n_substeps):
            mujoco.mj_step(model, data)
            self._copy_raw(data, values[k], rotations[k])
        total = self._fill(values, rotations).sum(axis=0)  # in substep order, as s0 + s1 + …
        total /= n_substeps
        return self._reading(total)

    def average(self, sensordata: np.ndarray) -> list[SensorReading]:
        """The read-outs of T teams averaged over S recorded substeps, from ``sensordata``
        (T, S, nsensordata): what ``mujoco.rollout`` returns for T rollouts of S steps of this
        read-out's model (or of models with its :attr:`fingerprint`).

        Team t's read-out equals, bit for bit, :meth:`step_averaged` over the same S substeps:
        the same per-substep values (the F/T orientations from the frame-axis sensors, exact
        copies of ``site_xmat``), the same einsum per substep, summed in substep order. The
        fields of the T read-outs are views of one new array.
        """
        if not self.from_sensordata:
            raise ValueError(
                "this model has no frame-axis sensors on its F/T sites (coop_envs.sim.scene.Scene "
                "adds them): step it with step_averaged"
            )
        sensordata = np.asarray(sensordata)
        if sensordata.ndim != 3 or sensordata.shape[2] != self.nsensordata:
            raise ValueError(
                f"sensordata must be (teams, substeps, {self.nsensordata}), "
                f"got shape {sensordata.shape}"
            )
        teams, count = sensordata.shape[:2]
        if teams == 0 or count == 0:
            raise ValueError(f"sensordata needs ≥ 1 team and substep, got shape {sensordata.shape}")
        flat = sensordata.reshape(teams * count, self.nsensordata)
        values = np.take(flat, self._raw_index, axis=1)
        rotations = np.take(flat, self._rotation_index, axis=1).reshape(
            teams * count, len(self._ft_site_rows), 9
        )
        rows = self._fill(values, rotations).reshape(teams, count, self._n, self._width)
        total = rows.sum(axis=1)  # in substep order, as s0 + s1 + …
        total /= count
        return [self._reading(row) for row in total]

    def zmp(self, data: mujoco.MjData, reading: SensorReading | None = None) -> ZmpEstimate:
        """ZMP of every robot from its ankle F/T sensors, batched: fields have leading axis n.

        The F/T frame poses come from the simulator's kinematics (for metrics and logging); a
        controller computes the same poses with its own model (``HumanoidModel.frame_pose``) and
        calls :func:`~coop_envs.sim.zmp.zmp_from_ankle_ft` itself. A foot carries weight when
        its vertical force exceeds :attr:`min_normal_force` (1 % of the robot's weight).
        """
        if reading is None:
            reading = self.read(data)
        rot = data.site_xmat[self.ankle_sites].reshape(*self.ankle_sites.shape, 3, 3)
        return zmp_from_ankle_ft(
            reading.ground_wrench,
            data.site_xpos[self.ankle_sites],
            rot,
            self.ft_heights,
            self.min_normal_force,
        )
