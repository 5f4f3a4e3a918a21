<mujoco model="hoap2_like">
  <compiler angle="radian"/>

  <option timestep="0.001" integrator="implicitfast"/>

  <size nkey="1"/>

  <worldbody>
    <body name="waist">
      <inertial pos="0 0 0.012987" mass="0.5" diaginertia="0.000409358 0.000288132 0.000472606"/>
      <joint name="root" type="free"/>
      <geom name="waist_geom" size="0.0324675 0.0422078 0.025974" pos="0 0 0.012987" type="box" contype="0" conaffinity="0" group="1" rgba="0.7 0.7 0.75 1"/>
      <site name="imu" size="0.01" group="3"/>
      <body name="right_hip_yaw_link" pos="0 -0.0276364 0">
        <inertial pos="0 0 0.0162338" mass="0.155828" diaginertia="1.86167e-05 1.86167e-05 9.85589e-06"/>
        <joint name="right_hip_yaw" range="-0.785398 0.523599" armature="0.00674838" damping="0.0236867" limited="true"/>
        <geom name="right_hip_yaw_link_geom" size="0.00974026 0.00974026 0.0162338" pos="0 0 0.0162338" type="box" contype="0" conaffinity="0" group="1" rgba="0.7 0.7 0.75 1"/>
        <body name="right_hip_roll_link" pos="0 -0.0113636 0">
          <inertial pos="0 0 0" mass="0.155828" diaginertia="1.75216e-05 2.24495e-05 2.24495e-05"/>
          <joint name="right_hip_roll" range="-0.610865 0.349066" armature="0.00674838" damping="0.0236867" axis="1 0 0" limited="true"/>
          <geom name="right_hip_roll_link_geom" size="0.0162338 0.012987 0.012987" type="box" contype="0" conaffinity="0" group="1" rgba="0.7 0.7 0.75 1"/>
          <body name="right_hip_pitch_link">
            <inertial pos="0 0 -0.045" mass="0.327239" diaginertia="0.000301446 0.000301446 5.74927e-05"/>
            <joint name="right_hip_pitch" range="-2.18166 0.733038" armature="0.00674838" damping="0.0236867" axis="0 1 0" limited="true"/>
            <geom name="right_hip_pitch_link_geom" size="0.0162338 0.0162338 0.05" pos="0 0 -0.045" type="box" contype="0" conaffinity="0" group="1" rgba="0.7 0.7 0.75 1"/>
            <body name="right_knee_link" pos="0 0 -0.1">
              <inertial pos="0 0 -0.045" mass="0.272699" diaginertia="0.000246653 0.000246653 3.88076e-05"/>
              <joint name="right_knee" range="-0.0349066 2.61799" armature="0.00674838" damping="0.0236867" axis="0 1 0" limited="true"/>
              <geom name="right_knee_link_geom" size="0.0146104 0.0146104 0.05" pos="0 0 -0.045" type="box" contype="0" conaffinity="0" group="1" rgba="0.7 0.7 0.75 1"/>
              <body name="right_ankle_pitch_link" pos="0 0 -0.1">
                <inertial pos="0 0 0" mass="0.0467485" diaginertia="3.0389e-06 2.05331e-06 3.0389e-06"/>
                <joint name="right_ankle_pitch" range="-1.309 0.733038" armature="0.00674838" damping="0.0236867" axis="0 1 0" limited="true"/>
                <geom name="right_ankle_pitch_link_geom" size="0.00811688 0.0113636 0.00811688" type="box" contype="0" conaffinity="0" group="1" rgba="0.7 0.7 0.75 1"/>
                <body name="right_ankle_roll_link">
                  <inertial pos="0 0 -0.0066039" mass="0.155828" diaginertia="5.68748e-06 8.97278e-06 1.01297e-05"/>
                  <joint name="right_ankle_roll" range="-0.349066 0.610865" armature="0.00674838" damping="0.0236867" axis="1 0 0" limited="true"/>
                  <geom name="right_ankle_roll_link_geom" size="0.0113636 0.00811688 0.0066039" pos="0 0 -0.0066039" type="box" contype="0" conaffinity="0" group="1" rgba="0.7 0.7 0.75 1"/>
                  <body name="right_foot" pos="0 0 -0.022013">
                    <inertial pos="0 0 -0.00324675" mass="0.155828" diaginertia="1.85177e-05 4.18545e-05 5.92771e-05"/>
                    <geom name="right_foot_geom" size="0.0282 0.0186 0.00324675" pos="0 0 -0.00324675" type="box" contype="0" conaffinity="0" group="1" rgba="0.7 0.7 0.75 1"/>
                    <geom name="sole_right_box" size="0.047 0.031 0.00324675" pos="0 0 -0.00974026" type="box" solref="0.004" rgba="0.25 0.25 0.3 1"/>
                    <site name="ankle_ft_right" size="0.01" group="3"/>
                    <site name="sole_right" size="0.01" pos="0 0 -0.012987" group="3"/>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
      <body name="left_hip_yaw_link" pos="0 0.0276364 0">
        <inertial pos="0 0 0.0162338" mass="0.155828" diaginertia="1.86167e-05 1.86167e-05 9.85589e-06"/>
        <joint name="left_hip_yaw" range="-0.523599 0.785398" armature="0.00674838" damping="0.0236867" limited="true"/>
        <geom name="left_hip_yaw_link_geom" size="0.00974026 0.00974026 0.0162338" pos="0 0 0.0162338" type="box" contype="0" conaffinity="0" group="1" rgba="0.7 0.7 0.75 1"/>
        <body name="left_hip_roll_link" pos="0 0.0113636 0">
          <inertial pos="0 0 0" mass="0.155828" diaginertia="1.75216e-05 2.24495e-05 2.24495e-05"/>
          <joint name="left_hip_roll" range="-0.349066 0.610865" armature="0.00674838" damping="0.0236867" axis="1 0 0" limited="true"/>
          <geom name="left_hip_roll_link_geom" size="0.0162338 0.012987 0.012987" type="box" contype="0" conaffinity="0" group="1" rgba="0.7 0.7 0.75 1"/>
          <body name="left_hip_pitch_link">
            <inertial pos="0 0 -0.045" mass="0.327239" diaginertia="0.000301446 0.000301446 5.74927e-05"/>
            <joint name="left_hip_pitch" range="-2.18166 0.733038" armature="0.00674838" damping="0.0236867" axis="0 1 0" limited="true"/>
            <geom name="left_hip_pitch_link_geom" size="0.0162338 0.0162338 0.05" pos="0 0 -0.045" type="box" contype="0" conaffinity="0" group="1" rgba="0.7 0.7 0.75 1"/>
            <body name="left_knee_link" pos="0 0 -0.1">
              <inertial pos="0 0 -0.045" mass="0.272699" diaginertia="0.000246653 0.000246653 3.88076e-05"/>
              <joint name="left_knee" range="-0.0349066 2.61799" armature="0.00674838" damping="0.0236867" axis="0 1 0" limited="true"/>
              <geom name="left_knee_link_geom" size="0.0146104 0.0146104 0.05" pos="0 0 -0.045" type="box" contype="0" conaffinity="0" group="1" rgba="0.7 0.7 0.75 1"/>
              <body name="left_ankle_pitch_link" pos="0 0 -0.1">
                <inertial pos="0 0 0" mass="0.0467485" diaginertia="3.0389e-06 2.05331e-06 3.0389e-06"/>
                <joint name="left_ankle_pitch" range="-1.309 0.733038" armature="0.00674838" damping="0.0236867" axis="0 1 0" limited="true"/>
                <geom name="left_ankle_pitch_link_geom" size="0.00811688 0.0113636 0.00811688" type="box" contype="0" conaffinity="0" group="1" rgba="0.7 0.7 0.75 1"/>
                <body name="left_ankle_roll_link">
                  <inertial pos="0 0 -0.0066039" mass="0.155828" diaginertia="5.68748e-06 8.97278e-06 1.01297e-05"/>
                  <joint name="left_ankle_roll" range="-0.610865 0.349066" armature="0.00674838" damping="0.0236867" axis="1 0 0" limited="true"/>
                  <geom name="left_ankle_roll_link_geom" size="0.0113636 0.00811688 0.0066039" pos="0 0 -0.0066039" type="box" contype="0" conaffinity="0" group="1" rgba="0.7 0.7 0.75 1"/>
                  <body name="left_foot" pos="0 0 -0.022013">
                    <inertial pos="0 0 -0.00324675" mass="0.155828" diaginertia="1.85177e-05 4.18545e-05 5.92771e-05"/>
                    <geom name="left_foot_geom" size="0.0282 0.0186 0.00324675" pos="0 0 -0.00324675" type="box" contype="0" conaffinity="0" group="1" rgba="0.7 0.7 0.75 1"/>
                    <geom name="sole_left_box" size="0.047 0.031 0.00324675" pos="0 0 -0.00974026" type="box" solref="0.004" rgba="0.25 0.25 0.3 1"/>
                    <site name="ankle_ft_left" size="0.01" group="3"/>
                    <site name="sole_left" size="0.01" pos="0 0 -0.012987" group="3"/>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
      <body name="chest_yaw_link" pos="0.0103896 0 0.112987">
        <inertial pos="0 0 0" mass="0.193496" diaginertia="4.57169e-05 2.27701e-05 6.40812e-05"/>
        <joint name="chest_yaw" range="-0.785398 0.785398" armature="0.00674838" damping="0.0236867" limited="true"/>
        <geom name="chest_yaw_link_geom" size="0.0178571 0.025974 0.00584416" type="box" contype="0" conaffinity="0" group="1" rgba="0.7 0.7 0.75 1"/>
        <body name="chest_pitch_link">
          <inertial pos="0 0 0.0584416" mass="2.1865" diaginertia="0.00445611 0.00341891 0.00289647"/>
          <joint name="chest_pitch" range="-0.0872665 1.0472" armature="0.00674838" damping="0.0236867" axis="0 1 0" limited="true"/>
          <geom name="chest_pitch_link_geom" size="0.0357143 0.0519481 0.0584416" pos="0 0 0.0584416" type="box" contype="0" conaffinity="0" group="1" rgba="0.7 0.7 0.75 1"/>
          <body name="head" pos="0 0 0.122403">
            <inertial pos="0 0 0" mass="0.09" diaginertia="4.59184e-05 4.59184e-05 4.59184e-05"/>
            <geom name="head_geom" size="0.0357143" contype="0" conaffinity="0" group="1" rgba="0.7 0.7 0.75 1"/>
          </body>
          <body name="right_shoulder_pitch_link" pos="0.0025974 -0.0995 0.0587662">
            <inertial pos="0 0 0" mass="0.135818" diaginertia="1.52716e-05 1.52716e-05 1.52716e-05"/>
            <joint name="right_shoulder_pitch" range="-3.14159 1.0472" armature="0.00134968" damping="0.0118434" axis="0 1 0" limited="true"/>
            <geom name="right_shoulder_pitch_link_geom" size="0.012987 0.012987 0.012987" type="box" contype="0" conaffinity="0" group="1" rgba="0.7 0.7 0.75 1"/>
            <body name="right_shoulder_roll_link">
              <inertial pos="0 0 -0.012987" mass="0.135818" diaginertia="1.25227e-05 1.25227e-05 9.77384e-06"/>
              <joint name="right_shoulder_roll" range="-1.65806 0.174533" armature="0.00134968" damping="0.0118434" axis="1 0 0" limited="true"/>
              <geom name="right_shoulder_roll_link_geom" size="0.0103896 0.0103896 0.012987" pos="0 0 -0.012987" type="box" contype="0" conaffinity="0" group="1" rgba="0.7 0.7 0.75 1"/>
              <body name="right_shoulder_yaw_link">
                <inertial pos="0 0 -0.0505" mass="0.241455" diaginertia="0.000216252 0.000216252 2.19911e-05"/>
                <joint name="right_shoulder_yaw" range="-1.6057 1.6057" armature="0.00134968" damping="0.0118434" limited="true"/>
                <geom name="right_shoulder_yaw_link_geom" size="0.0116883 0.0116883 0.0505" pos="0 0 -0.0505" type="box" contype="0" conaffinity="0" group="1" rgba="0.7 0.7 0.75 1"/>
                <body name="right_elbow_link" pos="0 0 -0.101">
                  <inertial pos="0 0 -0.045" mass="0.196182" diaginertia="0.000170544 0.000170544 1.41178e-05"/>
                  <joint name="right_elbow" range="-2.3911 0.0349066" armature="0.00134968" damping="0.0118434" axis="0 1 0" limited="true"/>
                  <geom name="right_elbow_link_geom" size="0.0103896 0.0103896 0.05" pos="0 0 -0.045" type="box" contype="0" conaffinity="0" group="1" rgba="0.7 0.7 0.75 1"/>
                  <body name="right_wrist_yaw_link" pos="0 0 -0.1">
                    <inertial pos="0 0 0" mass="0.0301818" diaginertia="8.48424e-07 8.48424e-07 8.48424e-07"/>
                    <joint name="right_wrist_yaw" range="-1.6057 1.6057" armature="0.00134968" damping="0.0118434" limited="true"/>
                    <geom name="right_wrist_yaw_link_geom" size="0.00649351 0.00649351 0.00649351" type="box" contype="0" conaffinity="0" group="1" rgba="0.7 0.7 0.75 1"/>
                    <body name="right_wrist_pitch_link">
                      <inertial pos="0 0 0" mass="0.0301818" diaginertia="6.95707e-07 5.42991e-07 6.95707e-07"/>
                      <joint name="right_wrist_pitch" range="-1.6057 1.6057" armature="0.00134968" damping="0.0118434" axis="0 1 0" limited="true"/>
                      <geom name="right_wrist_pitch_link_geom" size="0.00519481 0.00649351 0.00519481" type="box" contype="0" conaffinity="0" group="1" rgba="0.7 0.7 0.75 1"/>
                      <body name="right_wrist_roll_link">
                        <inertial pos="0 0 -0.00487013" mass="0.0301818" diaginertia="6.62831e-07 6.62831e-07 8.48424e-07"/>
                        <joint name="right_wrist_roll" range="-1.6057 1.6057" armature="0.00134968" damping="0.0118434" axis="1 0 0" limited="true"/>
                        <geom name="right_wrist_roll_link_geom" size="0.00649351 0.00649351 0.00487013" pos="0 0 -0.00487013" type="box" contype="0" conaffinity="0" group="1" rgba="0.7 0.7 0.75 1"/>
                        <body name="right_hand" pos="0 0 -0.00974026">
                          <inertial pos="0 0 -0.0162338" mass="0.0301818" diaginertia="4.7989e-06 3.31415e-06 2.8104e-06"/>
                          <geom name="right_hand_geom" size="0.00811688 0.0146104 0.0162338" pos="0 0 -0.0162338" type="box" contype="0" conaffinity="0" group="1" rgba="0.7 0.7 0.75 1"/>
                          <site name="wrist_ft_right" size="0.01" group="3"/>
                          <site name="grasp_right" size="0.015" pos="0 0 -0.0194805" quat="0.707107 -0.707107 0 0" group="3"/>
                        </body>
                      </body>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
          <body name="left_shoulder_pitch_link" pos="0.0025974 0.0995 0.0587662">
            <inertial pos="0 0 0" mass="0.135818" diaginertia="1.52716e-05 1.52716e-05 1.52716e-05"/>
            <joint name="left_shoulder_pitch" range="-3.14159 1.0472" armature="0.00134968" damping="0.0118434" axis="0 1 0" limited="true"/>
            <geom name="left_shoulder_pitch_link_geom" size="0.012987 0.012987 0.012987" type="box" contype="0" conaffinity="0" group="1" rgba="0.7 0.7 0.75 1"/>
            <body name="left_shoulder_roll_link">
              <inertial pos="0 0 -0.012987" mass="0.135818" diaginertia="1.25227e-05 1.25227e-05 9.77384e-06"/>
              <joint name="left_shoulder_roll" range="-0.174533 1.65806" armature="0.00134968" damping="0.0118434" axis="1 0 0" limited="true"/>
              <geom name="left_shoulder_roll_link_geom" size="0.0103896 0.0103896 0.012987" pos="0 0 -0.012987" type="box" contype="0" conaffinity="0" group="1" rgba="0.7 0.7 0.75 1"/>
              <body name="left_shoulder_yaw_link">
                <inertial pos="0 0 -0.0505" mass="0.241455" diaginertia="0.000216252 0.000216252 2.19911e-05"/>
                <joint name="left_shoulder_yaw" range="-1.6057 1.6057" armature="0.00134968" damping="0.0118434" limited="true"/>
                <geom name="left_shoulder_yaw_link_geom" size="0.0116883 0.0116883 0.0505" pos="0 0 -0.0505" type="box" contype="0" conaffinity="0" group="1" rgba="0.7 0.7 0.75 1"/>
                <body name="left_elbow_link" pos="0 0 -0.101">
                  <inertial pos="0 0 -0.045" mass="0.196182" diaginertia="0.000170544 0.000170544 1.41178e-05"/>
                  <joint name="left_elbow" range="-2.3911 0.0349066" armature="0.00134968" damping="0.0118434" axis="0 1 0" limited="true"/>
                  <geom name="left_elbow_link_geom" size="0.0103896 0.0103896 0.05" pos="0 0 -0.045" type="box" contype="0" conaffinity="0" group="1" rgba="0.7 0.7 0.75 1"/>
                  <body name="left_wrist_yaw_link" pos="0 0 -0.1">
                    <inertial pos="0 0 0" mass="0.0301818" diaginertia="8.48424e-07 8.48424e-07 8.48424e-07"/>
                    <joint name="left_wrist_yaw" range="-1.6057 1.6057" armature="0.00134968" damping="0.0118434" limited="true"/>
                    <geom name="left_wrist_yaw_link_geom" size="0.00649351 0.00649351 0.00649351" type="box" contype="0" conaffinity="0" group="1" rgba="0.7 0.7 0.75 1"/>
                    <body name="left_wrist_pitch_link">
                      <inertial pos="0 0 0" mass="0.0301818" diaginertia="6.95707e-07 5.42991e-07 6.95707e-07"/>
                      <joint name="left_wrist_pitch" range="-1.6057 1.6057" armature="0.00134968" damping="0.0118434" axis="0 1 0" limited="true"/>
                      <geom name="left_wrist_pitch_link_geom" size="0.00519481 0.00649351 0.00519481" type="box" contype="0" conaffinity="0" group="1" rgba="0.7 0.7 0.75 1"/>
                      <body name="left_wrist_roll_link">
                        <inertial pos="0 0 -0.00487013" mass="0.0301818" diaginertia="6.62831e-07 6.62831e-07 8.48424e-07"/>
                        <joint name="left_wrist_roll" range="-1.6057 1.6057" armature="0.00134968" damping="0.0118434" axis="1 0 0" limited="true"/>
                        <geom name="left_wrist_roll_link_geom" size="0.00649351 0.00649351 0.00487013" pos="0 0 -0.00487013" type="box" contype="0" conaffinity="0" group="1" rgba="0.7 0.7 0.75 1"/>
                        <body name="left_hand" pos="0 0 -0.00974026">
                          <inertial pos="0 0 -0.0162338" mass="0.0301818" diaginertia="4.7989e-06 3.31415e-06 2.8104e-06"/>
                          <geom name="left_hand_geom" size="0.00811688 0.0146104 0.0162338" pos="0 0 -0.0162338" type="box" contype="0" conaffinity="0" group="1" rgba="0.7 0.7 0.75 1"/>
                          <site name="wrist_ft_left" size="0.01" group="3"/>
                          <site name="grasp_left" size="0.015" pos="0 0 -0.0194805" quat="0 0 0.707107 -0.707107" group="3"/>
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
    <general name="right_hip_yaw_kp" joint="right_hip_yaw" ctrlrange="-0.785398 0.523599" input="pos" biastype="affine" gainprm="415.7" biasprm="0 -415.7"/>
    <general name="right_hip_roll_kp" joint="right_hip_roll" ctrlrange="-0.610865 0.349066" input="pos" biastype="affine" gainprm="415.7" biasprm="0 -415.7"/>
    <general name="right_hip_pitch_kp" joint="right_hip_pitch" ctrlrange="-2.18166 0.733038" input="pos" biastype="affine" gainprm="415.7" biasprm="0 -415.7"/>
    <general name="right_knee_kp" joint="right_knee" ctrlrange="-0.0349066 2.61799" input="pos" biastype="affine" gainprm="415.7" biasprm="0 -415.7"/>
    <general name="right_ankle_pitch_kp" joint="right_ankle_pitch" ctrlrange="-1.309 0.733038" input="pos" biastype="affine" gainprm="415.7" biasprm="0 -415.7"/>
    <general name="right_ankle_roll_kp" joint="right_ankle_roll" ctrlrange="-0.349066 0.610865" input="pos" biastype="affine" gainprm="415.7" biasprm="0 -415.7"/>
    <general name="left_hip_yaw_kp" joint="left_hip_yaw" ctrlrange="-0.523599 0.785398" input="pos" biastype="affine" gainprm="415.7" biasprm="0 -415.7"/>
    <general name="left_hip_roll_kp" joint="left_hip_roll" ctrlrange="-0.349066 0.610865" input="pos" biastype="affine" gainprm="415.7" biasprm="0 -415.7"/>
    <general name="left_hip_pitch_kp" joint="left_hip_pitch" ctrlrange="-2.18166 0.733038" input="pos" biastype="affine" gainprm="415.7" biasprm="0 -415.7"/>
    <general name="left_knee_kp" joint="left_knee" ctrlrange="-0.0349066 2.61799" input="pos" biastype="affine" gainprm="415.7" biasprm="0 -415.7"/>
    <general name="left_ankle_pitch_kp" joint="left_ankle_pitch" ctrlrange="-1.309 0.733038" input="pos" biastype="affine" gainprm="415.7" biasprm="0 -415.7"/>
    <general name="left_ankle_roll_kp" joint="left_ankle_roll" ctrlrange="-0.610865 0.349066" input="pos" biastype="affine" gainprm="415.7" biasprm="0 -415.7"/>
    <general name="chest_yaw_kp" joint="chest_yaw" ctrlrange="-0.785398 0.785398" input="pos" biastype="affine" gainprm="415.7" biasprm="0 -415.7"/>
    <general name="chest_pitch_kp" joint="chest_pitch" ctrlrange="-0.0872665 1.0472" input="pos" biastype="affine" gainprm="415.7" biasprm="0 -415.7"/>
    <general name="right_shoulder_pitch_kp" joint="right_shoulder_pitch" ctrlrange="-3.14159 1.0472" input="pos" biastype="affine" gainprm="124.71" biasprm="0 -124.71"/>
    <general name="right_shoulder_roll_kp" joint="right_shoulder_roll" ctrlrange="-1.65806 0.174533" input="pos" biastype="affine" gainprm="124.71" biasprm="0 -124.71"/>
    <general name="right_shoulder_yaw_kp" joint="right_shoulder_yaw" ctrlrange="-1.6057 1.6057" input="pos" biastype="affine" gainprm="124.71" biasprm="0 -124.71"/>
    <general name="right_elbow_kp" joint="right_elbow" ctrlrange="-2.3911 0.0349066" input="pos" biastype="affine" gainprm="124.71" biasprm="0 -124.71"/>
    <general name="right_wrist_yaw_kp" joint="right_wrist_yaw" ctrlrange="-1.6057 1.6057" input="pos" biastype="affine" gainprm="124.71" biasprm="0 -124.71"/>
    <general name="right_wrist_pitch_kp" joint="right_wrist_pitch" ctrlrange="-1.6057 1.6057" input="pos" biastype="affine" gainprm="124.71" biasprm="0 -124.71"/>
    <general name="right_wrist_roll_kp" joint="right_wrist_roll" ctrlrange="-1.6057 1.6057" input="pos" biastype="affine" gainprm="124.71" biasprm="0 -124.71"/>
    <general name="left_shoulder_pitch_kp" joint="left_shoulder_pitch" ctrlrange="-3.14159 1.0472" input="pos" biastype="affine" gainprm="124.71" biasprm="0 -124.71"/>
    <general name="left_shoulder_roll_kp" joint="left_shoulder_roll" ctrlrange="-0.174533 1.65806" input="pos" biastype="affine" gainprm="124.71" biasprm="0 -124.71"/>
    <general name="left_shoulder_yaw_kp" joint="left_shoulder_yaw" ctrlrange="-1.6057 1.6057" input="pos" biastype="affine" gainprm="124.71" biasprm="0 -124.71"/>
    <general name="left_elbow_kp" joint="left_elbow" ctrlrange="-2.3911 0.0349066" input="pos" biastype="affine" gainprm="124.71" biasprm="0 -124.71"/>
    <general name="left_wrist_yaw_kp" joint="left_wrist_yaw" ctrlrange="-1.6057 1.6057" input="pos" biastype="affine" gainprm="124.71" biasprm="0 -124.71"/>
    <general name="left_wrist_pitch_kp" joint="left_wrist_pitch" ctrlrange="-1.6057 1.6057" input="pos" biastype="affine" gainprm="124.71" biasprm="0 -124.71"/>
    <general name="left_wrist_roll_kp" joint="left_wrist_roll" ctrlrange="-1.6057 1.6057" input="pos" biastype="affine" gainprm="124.71" biasprm="0 -124.71"/>
    <general name="right_hip_yaw_kv" joint="right_hip_yaw" input="vel" biastype="affine" gainprm="2.36867" biasprm="0 0 -2.36867"/>
    <general name="right_hip_roll_kv" joint="right_hip_roll" input="vel" biastype="affine" gainprm="2.36867" biasprm="0 0 -2.36867"/>
    <general name="right_hip_pitch_kv" joint="right_hip_pitch" input="vel" biastype="affine" gainprm="2.36867" biasprm="0 0 -2.36867"/>
    <general name="right_knee_kv" joint="right_knee" input="vel" biastype="affine" gainprm="2.36867" biasprm="0 0 -2.36867"/>
    <general name="right_ankle_pitch_kv" joint="right_ankle_pitch" input="vel" biastype="affine" gainprm="2.36867" biasprm="0 0 -2.36867"/>
    <general name="right_ankle_roll_kv" joint="right_ankle_roll" input="vel" biastype="affine" gainprm="2.36867" biasprm="0 0 -2.36867"/>
    <general name="left_hip_yaw_kv" joint="left_hip_yaw" input="vel" biastype="affine" gainprm="2.36867" biasprm="0 0 -2.36867"/>
    <general name="left_hip_roll_kv" joint="left_hip_roll" input="vel" biastype="affine" gainprm="2.36867" biasprm="0 0 -2.36867"/>
    <general name="left_hip_pitch_kv" joint="left_hip_pitch" input="vel" biastype="affine" gainprm="2.36867" biasprm="0 0 -2.36867"/>
    <general name="left_knee_kv" joint="left_knee" input="vel" biastype="affine" gainprm="2.36867" biasprm="0 0 -2.36867"/>
    <general name="left_ankle_pitch_kv" joint="left_ankle_pitch" input="vel" biastype="affine" gainprm="2.36867" biasprm="0 0 -2.36867"/>
    <general name="left_ankle_roll_kv" joint="left_ankle_roll" input="vel" biastype="affine" gainprm="2.36867" biasprm="0 0 -2.36867"/>
    <general name="chest_yaw_kv" joint="chest_yaw" input="vel" biastype="affine" gainprm="2.36867" biasprm="0 0 -2.36867"/>
    <general name="chest_pitch_kv" joint="chest_pitch" input="vel" biastype="affine" gainprm="2.36867" biasprm="0 0 -2.36867"/>
    <general name="right_shoulder_pitch_kv" joint="right_shoulder_pitch" input="vel" biastype="affine" gainprm="0.710602" biasprm="0 0 -0.710602"/>
    <general name="right_shoulder_roll_kv" joint="right_shoulder_roll" input="vel" biastype="affine" gainprm="0.710602" biasprm="0 0 -0.710602"/>
    <general name="right_shoulder_yaw_kv" joint="right_shoulder_yaw" input="vel" biastype="affine" gainprm="0.710602" biasprm="0 0 -0.710602"/>
    <general name="right_elbow_kv" joint="right_elbow" input="vel" biastype="affine" gainprm="0.710602" biasprm="0 0 -0.710602"/>
    <general name="right_wrist_yaw_kv" joint="right_wrist_yaw" input="vel" biastype="affine" gainprm="0.710602" biasprm="0 0 -0.710602"/>
    <general name="right_wrist_pitch_kv" joint="right_wrist_pitch" input="vel" biastype="affine" gainprm="0.710602" biasprm="0 0 -0.710602"/>
    <general name="right_wrist_roll_kv" joint="right_wrist_roll" input="vel" biastype="affine" gainprm="0.710602" biasprm="0 0 -0.710602"/>
    <general name="left_shoulder_pitch_kv" joint="left_shoulder_pitch" input="vel" biastype="affine" gainprm="0.710602" biasprm="0 0 -0.710602"/>
    <general name="left_shoulder_roll_kv" joint="left_shoulder_roll" input="vel" biastype="affine" gainprm="0.710602" biasprm="0 0 -0.710602"/>
    <general name="left_shoulder_yaw_kv" joint="left_shoulder_yaw" input="vel" biastype="affine" gainprm="0.710602" biasprm="0 0 -0.710602"/>
    <general name="left_elbow_kv" joint="left_elbow" input="vel" biastype="affine" gainprm="0.710602" biasprm="0 0 -0.710602"/>
    <general name="left_wrist_yaw_kv" joint="left_wrist_yaw" input="vel" biastype="affine" gainprm="0.710602" biasprm="0 0 -0.710602"/>
    <general name="left_wrist_pitch_kv" joint="left_wrist_pitch" input="vel" biastype="affine" gainprm="0.710602" biasprm="0 0 -0.710602"/>
    <general name="left_wrist_roll_kv" joint="left_wrist_roll" input="vel" biastype="affine" gainprm="0.710602" biasprm="0 0 -0.710602"/>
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
    <key name="half_sitting" qpos="0 0 0.216234 1 0 0 0 0 0 -0.453786 0.872665 -0.418879 0 0 0 -0.453786 0.872665 -0.418879 0 0 0 0.261799 -0.174533 0 -0.523599 0 0 0 0.261799 0.174533 0 -0.523599 0 0 0" ctrl="0 0 -0.453786 0.872665 -0.418879 0 0 0 -0.453786 0.872665 -0.418879 0 0 0 0.261799 -0.174533 0 -0.523599 0 0 0 0.261799 0.174533 0 -0.523599 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0"/>
  </keyframe>
</mujoco>
