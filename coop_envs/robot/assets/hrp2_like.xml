<mujoco model="hrp2_like">
  <compiler angle="radian"/>

  <option timestep="0.001" integrator="implicitfast"/>

  <size nkey="1"/>

  <worldbody>
    <body name="waist">
      <inertial pos="0 0 0.04" mass="15" diaginertia="0.1165 0.082 0.1345"/>
      <joint name="root" type="free"/>
      <geom name="waist_geom" size="0.1 0.13 0.08" pos="0 0 0.04" type="box" contype="0" conaffinity="0" group="1" rgba="0.7 0.7 0.75 1"/>
      <site name="imu" size="0.01" group="3"/>
      <body name="right_hip_yaw_link" pos="0 -0.06 0">
        <inertial pos="0 0 0.05" mass="1" diaginertia="0.00113333 0.00113333 0.0006"/>
        <joint name="right_hip_yaw" range="-0.785398 0.523599" armature="0.5" damping="1" limited="true"/>
        <geom name="right_hip_yaw_link_geom" size="0.03 0.03 0.05" pos="0 0 0.05" type="box" contype="0" conaffinity="0" group="1" rgba="0.7 0.7 0.75 1"/>
        <body name="right_hip_roll_link" pos="0 -0.035 0">
          <inertial pos="0 0 0" mass="1" diaginertia="0.00106667 0.00136667 0.00136667"/>
          <joint name="right_hip_roll" range="-0.610865 0.349066" armature="0.5" damping="1" axis="1 0 0" limited="true"/>
          <geom name="right_hip_roll_link_geom" size="0.05 0.04 0.04" type="box" contype="0" conaffinity="0" group="1" rgba="0.7 0.7 0.75 1"/>
          <body name="right_hip_pitch_link">
            <inertial pos="0 0 -0.135" mass="2.1" diaginertia="0.0175 0.0175 0.0035"/>
            <joint name="right_hip_pitch" range="-2.18166 0.733038" armature="0.5" damping="1" axis="0 1 0" limited="true"/>
            <geom name="right_hip_pitch_link_geom" size="0.05 0.05 0.15" pos="0 0 -0.135" type="box" contype="0" conaffinity="0" group="1" rgba="0.7 0.7 0.75 1"/>
            <body name="right_knee_link" pos="0 0 -0.3">
              <inertial pos="0 0 -0.135" mass="1.75" diaginertia="0.0143062 0.0143062 0.0023625"/>
              <joint name="right_knee" range="-0.0349066 2.61799" armature="0.5" damping="1" axis="0 1 0" limited="true"/>
              <geom name="right_knee_link_geom" size="0.045 0.045 0.15" pos="0 0 -0.135" type="box" contype="0" conaffinity="0" group="1" rgba="0.7 0.7 0.75 1"/>
              <body name="right_ankle_pitch_link" pos="0 0 -0.3">
                <inertial pos="0 0 0" mass="0.3" diaginertia="0.000185 0.000125 0.000185"/>
                <joint name="right_ankle_pitch" range="-1.309 0.733038" armature="0.5" damping="1" axis="0 1 0" limited="true"/>
                <geom name="right_ankle_pitch_link_geom" size="0.025 0.035 0.025" type="box" contype="0" conaffinity="0" group="1" rgba="0.7 0.7 0.75 1"/>
                <body name="right_ankle_roll_link">
                  <inertial pos="0 0 -0.0195" mass="1" diaginertia="0.000335083 0.000535083 0.000616667"/>
                  <joint name="right_ankle_roll" range="-0.349066 0.610865" armature="0.5" damping="1" axis="1 0 0" limited="true"/>
                  <geom name="right_ankle_roll_link_geom" size="0.035 0.025 0.0195" pos="0 0 -0.0195" type="box" contype="0" conaffinity="0" group="1" rgba="0.7 0.7 0.75 1"/>
                  <body name="right_foot" pos="0 0 -0.065">
                    <inertial pos="0 0 -0.01" mass="1" diaginertia="0.000604653 0.001446 0.00198399"/>
                    <geom name="right_foot_geom" size="0.0651 0.0414 0.01" pos="0 0 -0.01" type="box" contype="0" conaffinity="0" group="1" rgba="0.7 0.7 0.75 1"/>
                    <geom name="sole_right_box" size="0.1085 0.069 0.01" pos="0 0 -0.03" type="box" solref="0.004" rgba="0.25 0.25 0.3 1"/>
                    <site name="ankle_ft_right" size="0.01" group="3"/>
                    <site name="sole_right" size="0.01" pos="0 0 -0.04" group="3"/>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
      <body name="left_hip_yaw_link" pos="0 0.06 0">
        <inertial pos="0 0 0.05" mass="1" diaginertia="0.00113333 0.00113333 0.0006"/>
        <joint name="left_hip_yaw" range="-0.523599 0.785398" armature="0.5" damping="1" limited="true"/>
        <geom name="left_hip_yaw_link_geom" size="0.03 0.03 0.05" pos="0 0 0.05" type="box" contype="0" conaffinity="0" group="1" rgba="0.7 0.7 0.75 1"/>
        <body name="left_hip_roll_link" pos="0 0.035 0">
          <inertial pos="0 0 0" mass="1" diaginertia="0.00106667 0.00136667 0.00136667"/>
          <joint name="left_hip_roll" range="-0.349066 0.610865" armature="0.5" damping="1" axis="1 0 0" limited="true"/>
          <geom name="left_hip_roll_link_geom" size="0.05 0.04 0.04" type="box" contype="0" conaffinity="0" group="1" rgba="0.7 0.7 0.75 1"/>
          <body name="left_hip_pitch_link">
            <inertial pos="0 0 -0.135" mass="2.1" diaginertia="0.0175 0.0175 0.0035"/>
            <joint name="left_hip_pitch" range="-2.18166 0.733038" armature="0.5" damping="1" axis="0 1 0" limited="true"/>
            <geom name="left_hip_pitch_link_geom" size="0.05 0.05 0.15" pos="0 0 -0.135" type="box" contype="0" conaffinity="0" group="1" rgba="0.7 0.7 0.75 1"/>
            <body name="left_knee_link" pos="0 0 -0.3">
              <inertial pos="0 0 -0.135" mass="1.75" diaginertia="0.0143062 0.0143062 0.0023625"/>
              <joint name="left_knee" range="-0.0349066 2.61799" armature="0.5" damping="1" axis="0 1 0" limited="true"/>
              <geom name="left_knee_link_geom" size="0.045 0.045 0.15" pos="0 0 -0.135" type="box" contype="0" conaffinity="0" group="1" rgba="0.7 0.7 0.75 1"/>
              <body name="left_ankle_pitch_link" pos="0 0 -0.3">
                <inertial pos="0 0 0" mass="0.3" diaginertia="0.000185 0.000125 0.000185"/>
                <joint name="left_ankle_pitch" range="-1.309 0.733038" armature="0.5" damping="1" axis="0 1 0" limited="true"/>
                <geom name="left_ankle_pitch_link_geom" size="0.025 0.035 0.025" type="box" contype="0" conaffinity="0" group="1" rgba="0.7 0.7 0.75 1"/>
                <body name="left_ankle_roll_link">
                  <inertial pos="0 0 -0.0195" mass="1" diaginertia="0.000335083 0.000535083 0.000616667"/>
                  <joint name="left_ankle_roll" range="-0.610865 0.349066" armature="0.5" damping="1" axis="1 0 0" limited="true"/>
                  <geom name="left_ankle_roll_link_geom" size="0.035 0.025 0.0195" pos="0 0 -0.0195" type="box" contype="0" conaffinity="0" group="1" rgba="0.7 0.7 0.75 1"/>
                  <body name="left_foot" pos="0 0 -0.065">
                    <inertial pos="0 0 -0.01" mass="1" diaginertia="0.000604653 0.001446 0.00198399"/>
                    <geom name="left_foot_geom" size="0.0651 0.0414 0.01" pos="0 0 -0.01" type="box" contype="0" conaffinity="0" group="1" rgba="0.7 0.7 0.75 1"/>
                    <geom name="sole_left_box" size="0.1085 0.069 0.01" pos="0 0 -0.03" type="box" solref="0.004" rgba="0.25 0.25 0.3 1"/>
                    <site name="ankle_ft_left" size="0.01" group="3"/>
                    <site name="sole_left" size="0.01" pos="0 0 -0.04" group="3"/>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
      <body name="chest_yaw_link" pos="0.032 0 0.348">
        <inertial pos="0 0 0" mass="1" diaginertia="0.00224133 0.00111633 0.00314167"/>
        <joint name="chest_yaw" range="-0.785398 0.785398" armature="0.5" damping="1" limited="true"/>
        <geom name="chest_yaw_link_geom" size="0.055 0.08 0.018" type="box" contype="0" conaffinity="0" group="1" rgba="0.7 0.7 0.75 1"/>
        <body name="chest_pitch_link">
          <inertial pos="0 0 0.18" mass="11.3" diaginertia="0.218467 0.167617 0.142003"/>
          <joint name="chest_pitch" range="-0.0872665 1.0472" armature="0.5" damping="1" axis="0 1 0" limited="true"/>
          <geom name="chest_pitch_link_geom" size="0.11 0.16 0.18" pos="0 0 0.18" type="box" contype="0" conaffinity="0" group="1" rgba="0.7 0.7 0.75 1"/>
          <body name="head" pos="0 0 0.377">
            <inertial pos="0 0 0" mass="1.4" diaginertia="0.006776 0.006776 0.006776"/>
            <geom name="head_geom" size="0.11" contype="0" conaffinity="0" group="1" rgba="0.7 0.7 0.75 1"/>
          </body>
          <body name="right_shoulder_pitch_link" pos="0.008 -0.25 0.181">
            <inertial pos="0 0 0" mass="0.9" diaginertia="0.00096 0.00096 0.00096"/>
            <joint name="right_shoulder_pitch" range="-3.14159 1.0472" armature="0.1" damping="0.5" axis="0 1 0" limited="true"/>
            <geom name="right_shoulder_pitch_link_geom" size="0.04 0.04 0.04" type="box" contype="0" conaffinity="0" group="1" rgba="0.7 0.7 0.75 1"/>
            <body name="right_shoulder_roll_link">
              <inertial pos="0 0 -0.04" mass="0.9" diaginertia="0.0007872 0.0007872 0.0006144"/>
              <joint name="right_shoulder_roll" range="-1.65806 0.174533" armature="0.1" damping="0.5" axis="1 0 0" limited="true"/>
              <geom name="right_shoulder_roll_link_geom" size="0.032 0.032 0.04" pos="0 0 -0.04" type="box" contype="0" conaffinity="0" group="1" rgba="0.7 0.7 0.75 1"/>
              <body name="right_shoulder_yaw_link">
                <inertial pos="0 0 -0.125" mass="1.6" diaginertia="0.00902453 0.00902453 0.0013824"/>
                <joint name="right_shoulder_yaw" range="-1.6057 1.6057" armature="0.1" damping="0.5" limited="true"/>
                <geom name="right_shoulder_yaw_link_geom" size="0.036 0.036 0.125" pos="0 0 -0.125" type="box" contype="0" conaffinity="0" group="1" rgba="0.7 0.7 0.75 1"/>
                <body name="right_elbow_link" pos="0 0 -0.25">
                  <inertial pos="0 0 -0.1125" mass="1.3" diaginertia="0.00721457 0.00721457 0.000887467"/>
                  <joint name="right_elbow" range="-2.3911 0.0349066" armature="0.1" damping="0.5" axis="0 1 0" limited="true"/>
                  <geom name="right_elbow_link_geom" size="0.032 0.032 0.125" pos="0 0 -0.1125" type="box" contype="0" conaffinity="0" group="1" rgba="0.7 0.7 0.75 1"/>
                  <body name="right_wrist_yaw_link" pos="0 0 -0.25">
                    <inertial pos="0 0 0" mass="0.2" diaginertia="5.33333e-05 5.33333e-05 5.33333e-05"/>
                    <joint name="right_wrist_yaw" range="-1.6057 1.6057" armature="0.1" damping="0.5" limited="true"/>
                    <geom name="right_wrist_yaw_link_geom" size="0.02 0.02 0.02" type="box" contype="0" conaffinity="0" group="1" rgba="0.7 0.7 0.75 1"/>
                    <body name="right_wrist_pitch_link">
                      <inertial pos="0 0 0" mass="0.2" diaginertia="4.37333e-05 3.41333e-05 4.37333e-05"/>
                      <joint name="right_wrist_pitch" range="-1.6057 1.6057" armature="0.1" damping="0.5" axis="0 1 0" limited="true"/>
                      <geom name="right_wrist_pitch_link_geom" size="0.016 0.02 0.016" type="box" contype="0" conaffinity="0" group="1" rgba="0.7 0.7 0.75 1"/>
                      <body name="right_wrist_roll_link">
                        <inertial pos="0 0 -0.015" mass="0.2" diaginertia="4.16667e-05 4.16667e-05 5.33333e-05"/>
                        <joint name="right_wrist_roll" range="-1.6057 1.6057" armature="0.1" damping="0.5" axis="1 0 0" limited="true"/>
                        <geom name="right_wrist_roll_link_geom" size="0.02 0.02 0.015" pos="0 0 -0.015" type="box" contype="0" conaffinity="0" group="1" rgba="0.7 0.7 0.75 1"/>
                        <body name="right_hand" pos="0 0 -0.03">
                          <inertial pos="0 0 -0.05" mass="0.2" diaginertia="0.000301667 0.000208333 0.000176667"/>
                          <geom name="right_hand_geom" size="0.025 0.045 0.05" pos="0 0 -0.05" type="box" contype="0" conaffinity="0" group="1" rgba="0.7 0.7 0.75 1"/>
                          <site name="wrist_ft_right" size="0.01" group="3"/>
                          <site name="grasp_right" size="0.015" pos="0 0 -0.06" quat="0.707107 -0.707107 0 0" group="3"/>
                        </body>
                      </body>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
          <body name="left_shoulder_pitch_link" pos="0.008 0.25 0.181">
            <inertial pos="0 0 0" mass="0.9" diaginertia="0.00096 0.00096 0.00096"/>
            <joint name="left_shoulder_pitch" range="-3.14159 1.0472" armature="0.1" damping="0.5" axis="0 1 0" limited="true"/>
            <geom name="left_shoulder_pitch_link_geom" size="0.04 0.04 0.04" type="box" contype="0" conaffinity="0" group="1" rgba="0.7 0.7 0.75 1"/>
            <body name="left_shoulder_roll_link">
              <inertial pos="0 0 -0.04" mass="0.9" diaginertia="0.0007872 0.0007872 0.0006144"/>
              <joint name="left_shoulder_roll" range="-0.174533 1.65806" armature="0.1" damping="0.5" axis="1 0 0" limited="true"/>
              <geom name="left_shoulder_roll_link_geom" size="0.032 0.032 0.04" pos="0 0 -0.04" type="box" contype="0" conaffinity="0" group="1" rgba="0.7 0.7 0.75 1"/>
              <body name="left_shoulder_yaw_link">
                <inertial pos="0 0 -0.125" mass="1.6" diaginertia="0.00902453 0.00902453 0.0013824"/>
                <joint name="left_shoulder_yaw" range="-1.6057 1.6057" armature="0.1" damping="0.5" limited="true"/>
                <geom name="left_shoulder_yaw_link_geom" size="0.036 0.036 0.125" pos="0 0 -0.125" type="box" contype="0" conaffinity="0" group="1" rgba="0.7 0.7 0.75 1"/>
                <body name="left_elbow_link" pos="0 0 -0.25">
                  <inertial pos="0 0 -0.1125" mass="1.3" diaginertia="0.00721457 0.00721457 0.000887467"/>
                  <joint name="left_elbow" range="-2.3911 0.0349066" armature="0.1" damping="0.5" axis="0 1 0" limited="true"/>
                  <geom name="left_elbow_link_geom" size="0.032 0.032 0.125" pos="0 0 -0.1125" type="box" contype="0" conaffinity="0" group="1" rgba="0.7 0.7 0.75 1"/>
                  <body name="left_wrist_yaw_link" pos="0 0 -0.25">
                    <inertial pos="0 0 0" mass="0.2" diaginertia="5.33333e-05 5.33333e-05 5.33333e-05"/>
                    <joint name="left_wrist_yaw" range="-1.6057 1.6057" armature="0.1" damping="0.5" limited="true"/>
                    <geom name="left_wrist_yaw_link_geom" size="0.02 0.02 0.02" type="box" contype="0" conaffinity="0" group="1" rgba="0.7 0.7 0.75 1"/>
                    <body name="left_wrist_pitch_link">
                      <inertial pos="0 0 0" mass="0.2" diaginertia="4.37333e-05 3.41333e-05 4.37333e-05"/>
                      <joint name="left_wrist_pitch" range="-1.6057 1.6057" armature="0.1" damping="0.5" axis="0 1 0" limited="true"/>
                      <geom name="left_wrist_pitch_link_geom" size="0.016 0.02 0.016" type="box" contype="0" conaffinity="0" group="1" rgba="0.7 0.7 0.75 1"/>
                      <body name="left_wrist_roll_link">
                        <inertial pos="0 0 -0.015" mass="0.2" diaginertia="4.16667e-05 4.16667e-05 5.33333e-05"/>
                        <joint name="left_wrist_roll" range="-1.6057 1.6057" armature="0.1" damping="0.5" axis="1 0 0" limited="true"/>
                        <geom name="left_wrist_roll_link_geom" size="0.02 0.02 0.015" pos="0 0 -0.015" type="box" contype="0" conaffinity="0" group="1" rgba="0.7 0.7 0.75 1"/>
                        <body name="left_hand" pos="0 0 -0.03">
                          <inertial pos="0 0 -0.05" mass="0.2" diaginertia="0.000301667 0.000208333 0.000176667"/>
                          <geom name="left_hand_geom" size="0.025 0.045 0.05" pos="0 0 -0.05" type="box" contype="0" conaffinity="0" group="1" rgba="0.7 0.7 0.75 1"/>
                          <site name="wrist_ft_left" size="0.01" group="3"/>
                          <site name="grasp_left" size="0.015" pos="0 0 -0.06" quat="0 0 0.707107 -0.707107" group="3"/>
                        </body>
                      </body>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <general name="right_hip_yaw_kp" joint="right_hip_yaw" ctrlrange="-0.785398 0.523599" input="pos" biastype="affine" gainprm="10000" biasprm="0 -10000"/>
    <general name="right_hip_roll_kp" joint="right_hip_roll" ctrlrange="-0.610865 0.349066" input="pos" biastype="affine" gainprm="10000" biasprm="0 -10000"/>
    <general name="right_hip_pitch_kp" joint="right_hip_pitch" ctrlrange="-2.18166 0.733038" input="pos" biastype="affine" gainprm="10000" biasprm="0 -10000"/>
    <general name="right_knee_kp" joint="right_knee" ctrlrange="-0.0349066 2.61799" input="pos" biastype="affine" gainprm="10000" biasprm="0 -10000"/>
    <general name="right_ankle_pitch_kp" joint="right_ankle_pitch" ctrlrange="-1.309 0.733038" input="pos" biastype="affine" gainprm="10000" biasprm="0 -10000"/>
    <general name="right_ankle_roll_kp" joint="right_ankle_roll" ctrlrange="-0.349066 0.610865" input="pos" biastype="affine" gainprm="10000" biasprm="0 -10000"/>
    <general name="left_hip_yaw_kp" joint="left_hip_yaw" ctrlrange="-0.523599 0.785398" input="pos" biastype="affine" gainprm="10000" biasprm="0 -10000"/>
    <general name="left_hip_roll_kp" joint="left_hip_roll" ctrlrange="-0.349066 0.610865" input="pos" biastype="affine" gainprm="10000" biasprm="0 -10000"/>
    <general name="left_hip_pitch_kp" joint="left_hip_pitch" ctrlrange="-2.18166 0.733038" input="pos" biastype="affine" gainprm="10000" biasprm="0 -10000"/>
    <general name="left_knee_kp" joint="left_knee" ctrlrange="-0.0349066 2.61799" input="pos" biastype="affine" gainprm="10000" biasprm="0 -10000"/>
    <general name="left_ankle_pitch_kp" joint="left_ankle_pitch" ctrlrange="-1.309 0.733038" input="pos" biastype="affine" gainprm="10000" biasprm="0 -10000"/>
    <general name="left_ankle_roll_kp" joint="left_ankle_roll" ctrlrange="-0.610865 0.349066" input="pos" biastype="affine" gainprm="10000" biasprm="0 -10000"/>
    <general name="chest_yaw_kp" joint="chest_yaw" ctrlrange="-0.785398 0.785398" input="pos" biastype="affine" gainprm="10000" biasprm="0 -10000"/>
    <general name="chest_pitch_kp" joint="chest_pitch" ctrlrange="-0.0872665 1.0472" input="pos" biastype="affine" gainprm="10000" biasprm="0 -10000"/>
    <general name="right_shoulder_pitch_kp" joint="right_shoulder_pitch" ctrlrange="-3.14159 1.0472" input="pos" biastype="affine" gainprm="3000" biasprm="0 -3000"/>
    <general name="right_shoulder_roll_kp" joint="right_shoulder_roll" ctrlrange="-1.65806 0.174533" input="pos" biastype="affine" gainprm="3000" biasprm="0 -3000"/>
    <general name="right_shoulder_yaw_kp" joint="right_shoulder_yaw" ctrlrange="-1.6057 1.6057" input="pos" biastype="affine" gainprm="3000" biasprm="0 -3000"/>
    <general name="right_elbow_kp" joint="right_elbow" ctrlrange="-2.3911 0.0349066" input="pos" biastype="affine" gainprm="3000" biasprm="0 -3000"/>
    <general name="right_wrist_yaw_kp" joint="right_wrist_yaw" ctrlrange="-1.6057 1.6057" input="pos" biastype="affine" gainprm="3000" biasprm="0 -3000"/>
    <general name="right_wrist_pitch_kp" joint="right_wrist_pitch" ctrlrange="-1.6057 1.6057" input="pos" biastype="affine" gainprm="3000" biasprm="0 -3000"/>
    <general name="right_wrist_roll_kp" joint="right_wrist_roll" ctrlrange="-1.6057 1.6057" input="pos" biastype="affine" gainprm="3000" biasprm="0 -3000"/>
    <general name="left_shoulder_pitch_kp" joint="left_shoulder_pitch" ctrlrange="-3.14159 1.0472" input="pos" biastype="affine" gainprm="3000" biasprm="0 -3000"/>
    <general name="left_shoulder_roll_kp" joint="left_shoulder_roll" ctrlrange="-0.174533 1.65806" input="pos" biastype="affine" gainprm="3000" biasprm="0 -3000"/>
    <general name="left_shoulder_yaw_kp" joint="left_shoulder_yaw" ctrlrange="-1.6057 1.6057" input="pos" biastype="affine" gainprm="3000" biasprm="0 -3000"/>
    <general name="left_elbow_kp" joint="left_elbow" ctrlrange="-2.3911 0.0349066" input="pos" biastype="affine" gainprm="3000" biasprm="0 -3000"/>
    <general name="left_wrist_yaw_kp" joint="left_wrist_yaw" ctrlrange="-1.6057 1.6057" input="pos" biastype="affine" gainprm="3000" biasprm="0 -3000"/>
    <general name="left_wrist_pitch_kp" joint="left_wrist_pitch" ctrlrange="-1.6057 1.6057" input="pos" biastype="affine" gainprm="3000" biasprm="0 -3000"/>
    <general name="left_wrist_roll_kp" joint="left_wrist_roll" ctrlrange="-1.6057 1.6057" input="pos" biastype="affine" gainprm="3000" biasprm="0 -3000"/>
    <general name="right_hip_yaw_kv" joint="right_hip_yaw" input="vel" biastype="affine" gainprm="100" biasprm="0 0 -100"/>
    <general name="right_hip_roll_kv" joint="right_hip_roll" input="vel" biastype="affine" gainprm="100" biasprm="0 0 -100"/>
    <general name="right_hip_pitch_kv" joint="right_hip_pitch" input="vel" biastype="affine" gainprm="100" biasprm="0 0 -100"/>
    <general name="right_knee_kv" joint="right_knee" input="vel" biastype="affine" gainprm="100" biasprm="0 0 -100"/>
    <general name="right_ankle_pitch_kv" joint="right_ankle_pitch" input="vel" biastype="affine" gainprm="100" biasprm="0 0 -100"/>
    <general name="right_ankle_roll_kv" joint="right_ankle_roll" input="vel" biastype="affine" gainprm="100" biasprm="0 0 -100"/>
    <general name="left_hip_yaw_kv" joint="left_hip_yaw" input="vel" biastype="affine" gainprm="100" biasprm="0 0 -100"/>
    <general name="left_hip_roll_kv" joint="left_hip_roll" input="vel" biastype="affine" gainprm="100" biasprm="0 0 -100"/>
    <general name="left_hip_pitch_kv" joint="left_hip_pitch" input="vel" biastype="affine" gainprm="100" biasprm="0 0 -100"/>
    <general name="left_knee_kv" joint="left_knee" input="vel" biastype="affine" gainprm="100" biasprm="0 0 -100"/>
    <general name="left_ankle_pitch_kv" joint="left_ankle_pitch" input="vel" biastype="affine" gainprm="100" biasprm="0 0 -100"/>
    <general name="left_ankle_roll_kv" joint="left_ankle_roll" input="vel" biastype="affine" gainprm="100" biasprm="0 0 -100"/>
    <general name="chest_yaw_kv" joint="chest_yaw" input="vel" biastype="affine" gainprm="100" biasprm="0 0 -100"/>
    <general name="chest_pitch_kv" joint="chest_pitch" input="vel" biastype="affine" gainprm="100" biasprm="0 0 -100"/>
    <general name="right_shoulder_pitch_kv" joint="right_shoulder_pitch" input="vel" biastype="affine" gainprm="30" biasprm="0 0 -30"/>
    <general name="right_shoulder_roll_kv" joint="right_shoulder_roll" input="vel" biastype="affine" gainprm="30" biasprm="0 0 -30"/>
    <general name="right_shoulder_yaw_kv" joint="right_shoulder_yaw" input="vel" biastype="affine" gainprm="30" biasprm="0 0 -30"/>
    <general name="right_elbow_kv" joint="right_elbow" input="vel" biastype="affine" gainprm="30" biasprm="0 0 -30"/>
    <general name="right_wrist_yaw_kv" joint="right_wrist_yaw" input="vel" biastype="affine" gainprm="30" biasprm="0 0 -30"/>
    <general name="right_wrist_pitch_kv" joint="right_wrist_pitch" input="vel" biastype="affine" gainprm="30" biasprm="0 0 -30"/>
    <general name="right_wrist_roll_kv" joint="right_wrist_roll" input="vel" biastype="affine" gainprm="30" biasprm="0 0 -30"/>
    <general name="left_shoulder_pitch_kv" joint="left_shoulder_pitch" input="vel" biastype="affine" gainprm="30" biasprm="0 0 -30"/>
    <general name="left_shoulder_roll_kv" joint="left_shoulder_roll" input="vel" biastype="affine" gainprm="30" biasprm="0 0 -30"/>
    <general name="left_shoulder_yaw_kv" joint="left_shoulder_yaw" input="vel" biastype="affine" gainprm="30" biasprm="0 0 -30"/>
    <general name="left_elbow_kv" joint="left_elbow" input="vel" biastype="affine" gainprm="30" biasprm="0 0 -30"/>
    <general name="left_wrist_yaw_kv" joint="left_wrist_yaw" input="vel" biastype="affine" gainprm="30" biasprm="0 0 -30"/>
    <general name="left_wrist_pitch_kv" joint="left_wrist_pitch" input="vel" biastype="affine" gainprm="30" biasprm="0 0 -30"/>
    <general name="left_wrist_roll_kv" joint="left_wrist_roll" input="vel" biastype="affine" gainprm="30" biasprm="0 0 -30"/>
    <general name="right_hip_yaw_tau" joint="right_hip_yaw"/>
    <general name="right_hip_roll_tau" joint="right_hip_roll"/>
    <general name="right_hip_pitch_tau" joint="right_hip_pitch"/>
    <general name="right_knee_tau" joint="right_knee"/>
    <general name="right_ankle_pitch_tau" joint="right_ankle_pitch"/>
    <general name="right_ankle_roll_tau" joint="right_ankle_roll"/>
    <general name="left_hip_yaw_tau" joint="left_hip_yaw"/>
    <general name="left_hip_roll_tau" joint="left_hip_roll"/>
    <general name="left_hip_pitch_tau" joint="left_hip_pitch"/>
    <general name="left_knee_tau" joint="left_knee"/>
    <general name="left_ankle_pitch_tau" joint="left_ankle_pitch"/>
    <general name="left_ankle_roll_tau" joint="left_ankle_roll"/>
    <general name="chest_yaw_tau" joint="chest_yaw"/>
    <general name="chest_pitch_tau" joint="chest_pitch"/>
    <general name="right_shoulder_pitch_tau" joint="right_shoulder_pitch"/>
    <general name="right_shoulder_roll_tau" joint="right_shoulder_roll"/>
    <general name="right_shoulder_yaw_tau" joint="right_shoulder_yaw"/>
    <general name="right_elbow_tau" joint="right_elbow"/>
    <general name="right_wrist_yaw_tau" joint="right_wrist_yaw"/>
    <general name="right_wrist_pitch_tau" joint="right_wrist_pitch"/>
    <general name="right_wrist_roll_tau" joint="right_wrist_roll"/>
    <general name="left_shoulder_pitch_tau" joint="left_shoulder_pitch"/>
    <general name="left_shoulder_roll_tau" joint="left_shoulder_roll"/>
    <general name="left_shoulder_yaw_tau" joint="left_shoulder_yaw"/>
    <general name="left_elbow_tau" joint="left_elbow"/>
    <general name="left_wrist_yaw_tau" joint="left_wrist_yaw"/>
    <general name="left_wrist_pitch_tau" joint="left_wrist_pitch"/>
    <general name="left_wrist_roll_tau" joint="left_wrist_roll"/>
  </actuator>

  <sensor>
    <jointpos joint="right_hip_yaw" name="right_hip_yaw_pos"/>
    <jointpos joint="right_hip_roll" name="right_hip_roll_pos"/>
    <jointpos joint="right_hip_pitch" name="right_hip_pitch_pos"/>
    <jointpos joint="right_knee" name="right_knee_pos"/>
    <jointpos joint="right_ankle_pitch" name="right_ankle_pitch_pos"/>
    <jointpos joint="right_ankle_roll" name="right_ankle_roll_pos"/>
    <jointpos joint="left_hip_yaw" name="left_hip_yaw_pos"/>
    <jointpos joint="left_hip_roll" name="left_hip_roll_pos"/>
    <jointpos joint="left_hip_pitch" name="left_hip_pitch_pos"/>
    <jointpos joint="left_knee" name="left_knee_pos"/>
    <jointpos joint="left_ankle_pitch" name="left_ankle_pitch_pos"/>
    <jointpos joint="left_ankle_roll" name="left_ankle_roll_pos"/>
    <jointpos joint="chest_yaw" name="chest_yaw_pos"/>
    <jointpos joint="chest_pitch" name="chest_pitch_pos"/>
    <jointpos joint="right_shoulder_pitch" name="right_shoulder_pitch_pos"/>
    <jointpos joint="right_shoulder_roll" name="right_shoulder_roll_pos"/>
    <jointpos joint="right_shoulder_yaw" name="right_shoulder_yaw_pos"/>
    <jointpos joint="right_elbow" name="right_elbow_pos"/>
    <jointpos joint="right_wrist_yaw" name="right_wrist_yaw_pos"/>
    <jointpos joint="right_wrist_pitch" name="right_wrist_pitch_pos"/>
    <jointpos joint="right_wrist_roll" name="right_wrist_roll_pos"/>
    <jointpos joint="left_shoulder_pitch" name="left_shoulder_pitch_pos"/>
    <jointpos joint="left_shoulder_roll" name="left_shoulder_roll_pos"/>
    <jointpos joint="left_shoulder_yaw" name="left_shoulder_yaw_pos"/>
    <jointpos joint="left_elbow" name="left_elbow_pos"/>
    <jointpos joint="left_wrist_yaw" name="left_wrist_yaw_pos"/>
    <jointpos joint="left_wrist_pitch" name="left_wrist_pitch_pos"/>
    <jointpos joint="left_wrist_roll" name="left_wrist_roll_pos"/>
    <jointvel joint="right_hip_yaw" name="right_hip_yaw_vel"/>
    <jointvel joint="right_hip_roll" name="right_hip_roll_vel"/>
    <jointvel joint="right_hip_pitch" name="right_hip_pitch_vel"/>
    <jointvel joint="right_knee" name="right_knee_vel"/>
    <jointvel joint="right_ankle_pitch" name="right_ankle_pitch_vel"/>
    <jointvel joint="right_ankle_roll" name="right_ankle_roll_vel"/>
    <jointvel joint="left_hip_yaw" name="left_hip_yaw_vel"/>
    <jointvel joint="left_hip_roll" name="left_hip_roll_vel"/>
    <jointvel joint="left_hip_pitch" name="left_hip_pitch_vel"/>
    <jointvel joint="left_knee" name="left_knee_vel"/>
    <jointvel joint="left_ankle_pitch" name="left_ankle_pitch_vel"/>
    <jointvel joint="left_ankle_roll" name="left_ankle_roll_vel"/>
    <jointvel joint="chest_yaw" name="chest_yaw_vel"/>
    <jointvel joint="chest_pitch" name="chest_pitch_vel"/>
    <jointvel joint="right_shoulder_pitch" name="right_shoulder_pitch_vel"/>
    <jointvel joint="right_shoulder_roll" name="right_shoulder_roll_vel"/>
    <jointvel joint="right_shoulder_yaw" name="right_shoulder_yaw_vel"/>
    <jointvel joint="right_elbow" name="right_elbow_vel"/>
    <jointvel joint="right_wrist_yaw" name="right_wrist_yaw_vel"/>
    <jointvel joint="right_wrist_pitch" name="right_wrist_pitch_vel"/>
    <jointvel joint="right_wrist_roll" name="right_wrist_roll_vel"/>
    <jointvel joint="left_shoulder_pitch" name="left_shoulder_pitch_vel"/>
    <jointvel joint="left_shoulder_roll" name="left_shoulder_roll_vel"/>
    <jointvel joint="left_shoulder_yaw" name="left_shoulder_yaw_vel"/>
    <jointvel joint="left_elbow" name="left_elbow_vel"/>
    <jointvel joint="left_wrist_yaw" name="left_wrist_yaw_vel"/>
    <jointvel joint="left_wrist_pitch" name="left_wrist_pitch_vel"/>
    <jointvel joint="left_wrist_roll" name="left_wrist_roll_vel"/>
    <framequat objtype="site" objname="imu" name="imu_quat"/>
    <gyro site="imu" name="imu_gyro"/>
    <accelerometer site="imu" name="imu_acc"/>
    <force site="ankle_ft_right" name="ankle_ft_right_force"/>
    <torque site="ankle_ft_right" name="ankle_ft_right_torque"/>
    <force site="ankle_ft_left" name="ankle_ft_left_force"/>
    <torque site="ankle_ft_left" name="ankle_ft_left_torque"/>
    <force site="wrist_ft_right" name="wrist_ft_right_force"/>
    <torque site="wrist_ft_right" name="wrist_ft_right_torque"/>
    <force site="wrist_ft_left" name="wrist_ft_left_force"/>
    <torque site="wrist_ft_left" name="wrist_ft_left_torque"/>
  </sensor>

  <keyframe>
    <key name="half_sitting" qpos="0 0 0.648702 1 0 0 0 0 0 -0.453786 0.872665 -0.418879 0 0 0 -0.453786 0.872665 -0.418879 0 0 0 0.261799 -0.174533 0 -0.523599 0 0 0 0.261799 0.174533 0 -0.523599 0 0 0" ctrl="0 0 -0.453786 0.872665 -0.418879 0 0 0 -0.453786 0.872665 -0.418879 0 0 0 0.261799 -0.174533 0 -0.523599 0 0 0 0.261799 0.174533 0 -0.523599 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0"/>
  </keyframe>
</mujoco>
