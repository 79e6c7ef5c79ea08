<mujoco model="hrp2_like">
  <!-- HRP-2-like humanoid: 58 kg, 1.54 m, a free base and 30 actuated hinges. Every number is
       sourced or marked as an estimate in README.md. Actuators are listed legs, arms, then
       chest and head: actuator order is not dof order (map through actuator_trnid). -->
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.001" integrator="Euler" cone="elliptic"/>

  <default>
    <default class="hrp2_like">
      <joint type="hinge"/>
      <motor gear="1"/>
      <site group="4" rgba="1 0.3 0.3 1"/>
      <default class="link">
        <!-- contype 1, conaffinity 0: may touch the floor (fall detection), never another link -->
        <geom contype="1" conaffinity="0" group="1" density="0" rgba="0.75 0.75 0.8 1"/>
      </default>
      <default class="visual">
        <geom contype="0" conaffinity="0" group="2" density="0" rgba="0.3 0.3 0.35 1"/>
      </default>
      <default class="sole">
        <!-- the four sole corners, the only geoms meant to touch the floor while walking;
             priority 1 makes their friction, solref and solimp those of the sole-floor pair -->
        <geom type="sphere" size="0.005" contype="1" conaffinity="0" condim="3"
              priority="1" friction="1 0.005 0.0001" solref="0.002 1" solimp="0.95 0.99 0.001"
              group="3" density="0" rgba="0.9 0.2 0.2 1"/>
      </default>
    </default>
  </default>

  <worldbody>
    <body name="pelvis" pos="0 0 0.765" childclass="hrp2_like">
      <freejoint name="root"/>
      <inertial pos="0 0 0" mass="9" diaginertia="0.0654 0.0447 0.0807"/>
      <geom name="pelvis_geom" class="link" type="box" pos="0 0 0" size="0.1 0.13 0.07"/>
      <site name="pelvis_imu" pos="0 0 0" size="0.01"/>
      <body name="left_hip_yaw_link" pos="0 0.06 -0.06">
        <inertial pos="0 0 0.03" mass="0.6" diaginertia="0.000555 0.000555 0.00075"/>
        <geom name="left_hip_yaw_link_geom" class="link" type="cylinder" pos="0 0 0.03" size="0.05 0.03"/>
        <joint name="left_hip_yaw" axis="0 0 1" range="-0.523599 0.785398" armature="0.05" damping="1"/>
        <body name="left_hip_roll_link">
          <inertial pos="0 0 0" mass="0.9" diaginertia="0.00096 0.00156 0.00156"/>
          <geom name="left_hip_roll_link_geom" class="link" type="box" pos="0 0 0" size="0.06 0.04 0.04"/>
          <joint name="left_hip_roll" axis="1 0 0" range="-0.349066 0.610865" armature="0.1" damping="1"/>
          <body name="left_thigh">
            <inertial pos="0 0.02 -0.15" mass="3.4" diaginertia="0.02856 0.02856 0.00612"/>
            <geom name="left_thigh_geom" class="link" type="cylinder" pos="0 0.02 -0.15" size="0.06 0.15"/>
            <joint name="left_hip_pitch" axis="0 1 0" range="-2.18166 0.733038" armature="0.1" damping="1"/>
            <body name="left_shank" pos="0 0.04 -0.3">
              <inertial pos="0 0 -0.15" mass="2.2" diaginertia="0.0181638 0.0181638 0.0033275"/>
              <geom name="left_shank_geom" class="link" type="cylinder" pos="0 0 -0.15" size="0.055 0.15"/>
              <joint name="left_knee" axis="0 1 0" range="-0.0349066 2.61799" armature="0.1" damping="1"/>
              <body name="left_ankle_link" pos="0 0 -0.3">
                <inertial pos="0 0 0" mass="0.3" diaginertia="0.00018 0.00018 0.00018"/>
                <geom name="left_ankle_link_geom" class="link" type="box" pos="0 0 0" size="0.03 0.03 0.03"/>
                <joint name="left_ankle_pitch" axis="0 1 0" range="-1.309 0.733038" armature="0.06" damping="1"/>
                <body name="left_foot">
                  <inertial pos="0 0 -0.08" mass="1.2" diaginertia="0.00221 0.00601 0.00772"/>
                  <geom name="left_foot_geom" class="visual" type="box" pos="0 0 -0.08" size="0.12 0.07 0.025"/>
                  <joint name="left_ankle_roll" axis="1 0 0" range="-0.610865 0.349066" armature="0.06" damping="1"/>
                  <geom name="left_sole_front_left" class="sole" pos="0.12 0.07 -0.1"/>
                  <geom name="left_sole_front_right" class="sole" pos="0.12 -0.07 -0.1"/>
                  <geom name="left_sole_back_left" class="sole" pos="-0.12 0.07 -0.1"/>
                  <geom name="left_sole_back_right" class="sole" pos="-0.12 -0.07 -0.1"/>
                  <site name="left_sole" pos="0 0 -0.105" size="0.01"/>
                  <site name="left_ankle_ft" pos="0 0 0" size="0.01"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
      <body name="right_hip_yaw_link" pos="0 -0.06 -0.06">
        <inertial pos="0 0 0.03" mass="0.6" diaginertia="0.000555 0.000555 0.00075"/>
        <geom name="right_hip_yaw_link_geom" class="link" type="cylinder" pos="0 0 0.03" size="0.05 0.03"/>
        <joint name="right_hip_yaw" axis="0 0 1" range="-0.785398 0.523599" armature="0.05" damping="1"/>
        <body name="right_hip_roll_link">
          <inertial pos="0 0 0" mass="0.9" diaginertia="0.00096 0.00156 0.00156"/>
          <geom name="right_hip_roll_link_geom" class="link" type="box" pos="0 0 0" size="0.06 0.04 0.04"/>
          <joint name="right_hip_roll" axis="1 0 0" range="-0.610865 0.349066" armature="0.1" damping="1"/>
          <body name="right_thigh">
            <inertial pos="0 -0.02 -0.15" mass="3.4" diaginertia="0.02856 0.02856 0.00612"/>
            <geom name="right_thigh_geom" class="link" type="cylinder" pos="0 -0.02 -0.15" size="0.06 0.15"/>
            <joint name="right_hip_pitch" axis="0 1 0" range="-2.18166 0.733038" armature="0.1" damping="1"/>
            <body name="right_shank" pos="0 -0.04 -0.3">
              <inertial pos="0 0 -0.15" mass="2.2" diaginertia="0.0181638 0.0181638 0.0033275"/>
              <geom name="right_shank_geom" class="link" type="cylinder" pos="0 0 -0.15" size="0.055 0.15"/>
              <joint name="right_knee" axis="0 1 0" range="-0.0349066 2.61799" armature="0.1" damping="1"/>
              <body name="right_ankle_link" pos="0 0 -0.3">
                <inertial pos="0 0 0" mass="0.3" diaginertia="0.00018 0.00018 0.00018"/>
                <geom name="right_ankle_link_geom" class="link" type="box" pos="0 0 0" size="0.03 0.03 0.03"/>
                <joint name="right_ankle_pitch" axis="0 1 0" range="-1.309 0.733038" armature="0.06" damping="1"/>
                <body name="right_foot">
                  <inertial pos="0 0 -0.08" mass="1.2" diaginertia="0.00221 0.00601 0.00772"/>
                  <geom name="right_foot_geom" class="visual" type="box" pos="0 0 -0.08" size="0.12 0.07 0.025"/>
                  <joint name="right_ankle_roll" axis="1 0 0" range="-0.349066 0.610865" armature="0.06" damping="1"/>
                  <geom name="right_sole_front_left" class="sole" pos="0.12 0.07 -0.1"/>
                  <geom name="right_sole_front_right" class="sole" pos="0.12 -0.07 -0.1"/>
                  <geom name="right_sole_back_left" class="sole" pos="-0.12 0.07 -0.1"/>
                  <geom name="right_sole_back_right" class="sole" pos="-0.12 -0.07 -0.1"/>
                  <site name="right_sole" pos="0 0 -0.105" size="0.01"/>
                  <site name="right_ankle_ft" pos="0 0 0" size="0.01"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
      <body name="chest_link" pos="0 0 0.15">
        <inertial pos="0 0 0" mass="1" diaginertia="0.00175833 0.00175833 0.00245"/>
        <geom name="chest_link_geom" class="link" type="cylinder" pos="0 0 0" size="0.07 0.04"/>
        <joint name="chest_yaw" axis="0 0 1" range="-0.785398 0.785398" armature="0.1" damping="1"/>
        <body name="torso_link">
          <inertial pos="-0.02 0 0.18" mass="19.2" diaginertia="0.39232 0.31552 0.29312"/>
          <geom name="torso_link_geom" class="link" type="box" pos="-0.02 0 0.18" size="0.13 0.17 0.18"/>
          <joint name="chest_pitch" axis="0 1 0" range="-0.0872665 1.0472" armature="0.1" damping="1"/>
          <site name="torso" pos="0 0 0.2" size="0.01"/>
          <body name="neck" pos="0 0 0.38">
            <inertial pos="0 0 0.02" mass="0.3" diaginertia="0.0001075 0.0001075 0.000135"/>
            <geom name="neck_geom" class="link" type="cylinder" pos="0 0 0.02" size="0.03 0.02"/>
            <joint name="head_yaw" axis="0 0 1" range="-0.785398 0.785398" armature="0.01" damping="0.2"/>
            <body name="head_link">
              <inertial pos="0.02 0 0.13" mass="1.7" diaginertia="0.0120842 0.0131608 0.0102567"/>
              <geom name="head_link_geom" class="link" type="box" pos="0.02 0 0.13" size="0.1 0.09 0.115"/>
              <joint name="head_pitch" axis="0 1 0" range="-0.523599 0.785398" armature="0.01" damping="0.2"/>
              <site name="head" pos="0.02 0 0.13" size="0.01"/>
            </body>
          </body>
          <body name="left_shoulder_link" pos="0 0.25 0.33">
            <inertial pos="0 0 0" mass="0.8" diaginertia="0.000926667 0.000926667 0.001"/>
            <geom name="left_shoulder_link_geom" class="link" type="cylinder" pos="0 0 0" size="0.05 0.04"/>
            <joint name="left_shoulder_pitch" axis="0 1 0" range="-3.14159 1.0472" armature="0.03" damping="0.5"/>
            <body name="left_shoulder_roll_link">
              <inertial pos="0 0 -0.04" mass="0.7" diaginertia="0.000746667 0.000746667 0.000746667"/>
              <geom name="left_shoulder_roll_link_geom" class="link" type="box" pos="0 0 -0.04" size="0.04 0.04 0.04"/>
              <joint name="left_shoulder_roll" axis="1 0 0" range="-0.174533 1.65806" armature="0.03" damping="0.5"/>
              <body name="left_upper_arm">
                <inertial pos="0 0 -0.125" mass="1.3" diaginertia="0.00742896 0.00742896 0.00131625"/>
                <geom name="left_upper_arm_geom" class="link" type="cylinder" pos="0 0 -0.125" size="0.045 0.125"/>
                <joint name="left_shoulder_yaw" axis="0 0 1" range="-1.6057 1.6057" armature="0.02" damping="0.5"/>
                <body name="left_forearm" pos="0 0 -0.25">
                  <inertial pos="0 0 -0.125" mass="0.9" diaginertia="0.0050475 0.0050475 0.00072"/>
                  <geom name="left_forearm_geom" class="link" type="cylinder" pos="0 0 -0.125" size="0.04 0.125"/>
                  <joint name="left_elbow" axis="0 1 0" range="-2.26893 0.0698132" armature="0.02" damping="0.5"/>
                  <body name="left_wrist_link" pos="0 0 -0.25">
                    <inertial pos="0 0 0" mass="0.4" diaginertia="0.000205833 0.000205833 0.000245"/>
                    <geom name="left_wrist_link_geom" class="link" type="cylinder" pos="0 0 0" size="0.035 0.025"/>
                    <joint name="left_wrist_yaw" axis="0 0 1" range="-1.5708 1.5708" armature="0.01" damping="0.2"/>
                    <body name="left_hand">
                      <inertial pos="0 0 -0.06" mass="0.5" diaginertia="0.000683333 0.000483333 0.000333333"/>
                      <geom name="left_hand_geom" class="link" type="box" pos="0 0 -0.06" size="0.02 0.04 0.05"/>
                      <joint name="left_wrist_pitch" axis="0 1 0" range="-1.5708 1.5708" armature="0.01" damping="0.2"/>
                      <body name="left_finger" pos="0.025 0 -0.05">
                        <inertial pos="0 0 -0.04" mass="0.2" diaginertia="0.000148333 0.000113333 4.83333e-05"/>
                        <geom name="left_finger_geom" class="link" type="box" pos="0 0 -0.04" size="0.01 0.025 0.04"/>
                        <joint name="left_hand" axis="0 1 0" range="-0.261799 1.0472" armature="0.005" damping="0.2"/>
                      </body>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
          <body name="right_shoulder_link" pos="0 -0.25 0.33">
            <inertial pos="0 0 0" mass="0.8" diaginertia="0.000926667 0.000926667 0.001"/>
            <geom name="right_shoulder_link_geom" class="link" type="cylinder" pos="0 0 0" size="0.05 0.04"/>
            <joint name="right_shoulder_pitch" axis="0 1 0" range="-3.14159 1.0472" armature="0.03" damping="0.5"/>
            <body name="right_shoulder_roll_link">
              <inertial pos="0 0 -0.04" mass="0.7" diaginertia="0.000746667 0.000746667 0.000746667"/>
              <geom name="right_shoulder_roll_link_geom" class="link" type="box" pos="0 0 -0.04" size="0.04 0.04 0.04"/>
              <joint name="right_shoulder_roll" axis="1 0 0" range="-1.65806 0.174533" armature="0.03" damping="0.5"/>
              <body name="right_upper_arm">
                <inertial pos="0 0 -0.125" mass="1.3" diaginertia="0.00742896 0.00742896 0.00131625"/>
                <geom name="right_upper_arm_geom" class="link" type="cylinder" pos="0 0 -0.125" size="0.045 0.125"/>
                <joint name="right_shoulder_yaw" axis="0 0 1" range="-1.6057 1.6057" armature="0.02" damping="0.5"/>
                <body name="right_forearm" pos="0 0 -0.25">
                  <inertial pos="0 0 -0.125" mass="0.9" diaginertia="0.0050475 0.0050475 0.00072"/>
                  <geom name="right_forearm_geom" class="link" type="cylinder" pos="0 0 -0.125" size="0.04 0.125"/>
                  <joint name="right_elbow" axis="0 1 0" range="-2.26893 0.0698132" armature="0.02" damping="0.5"/>
                  <body name="right_wrist_link" pos="0 0 -0.25">
                    <inertial pos="0 0 0" mass="0.4" diaginertia="0.000205833 0.000205833 0.000245"/>
                    <geom name="right_wrist_link_geom" class="link" type="cylinder" pos="0 0 0" size="0.035 0.025"/>
                    <joint name="right_wrist_yaw" axis="0 0 1" range="-1.5708 1.5708" armature="0.01" damping="0.2"/>
                    <body name="right_hand">
                      <inertial pos="0 0 -0.06" mass="0.5" diaginertia="0.000683333 0.000483333 0.000333333"/>
                      <geom name="right_hand_geom" class="link" type="box" pos="0 0 -0.06" size="0.02 0.04 0.05"/>
                      <joint name="right_wrist_pitch" axis="0 1 0" range="-1.5708 1.5708" armature="0.01" damping="0.2"/>
                      <body name="right_finger" pos="0.025 0 -0.05">
                        <inertial pos="0 0 -0.04" mass="0.2" diaginertia="0.000148333 0.000113333 4.83333e-05"/>
                        <geom name="right_finger_geom" class="link" type="box" pos="0 0 -0.04" size="0.01 0.025 0.04"/>
                        <joint name="right_hand" axis="0 1 0" range="-0.261799 1.0472" armature="0.005" damping="0.2"/>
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
    <motor name="left_hip_yaw" joint="left_hip_yaw" ctrlrange="-80 80" forcerange="-80 80"/>
    <motor name="left_hip_roll" joint="left_hip_roll" ctrlrange="-160 160" forcerange="-160 160"/>
    <motor name="left_hip_pitch" joint="left_hip_pitch" ctrlrange="-200 200" forcerange="-200 200"/>
    <motor name="left_knee" joint="left_knee" ctrlrange="-300 300" forcerange="-300 300"/>
    <motor name="left_ankle_pitch" joint="left_ankle_pitch" ctrlrange="-200 200" forcerange="-200 200"/>
    <motor name="left_ankle_roll" joint="left_ankle_roll" ctrlrange="-120 120" forcerange="-120 120"/>
    <motor name="right_hip_yaw" joint="right_hip_yaw" ctrlrange="-80 80" forcerange="-80 80"/>
    <motor name="right_hip_roll" joint="right_hip_roll" ctrlrange="-160 160" forcerange="-160 160"/>
    <motor name="right_hip_pitch" joint="right_hip_pitch" ctrlrange="-200 200" forcerange="-200 200"/>
    <motor name="right_knee" joint="right_knee" ctrlrange="-300 300" forcerange="-300 300"/>
    <motor name="right_ankle_pitch" joint="right_ankle_pitch" ctrlrange="-200 200" forcerange="-200 200"/>
    <motor name="right_ankle_roll" joint="right_ankle_roll" ctrlrange="-120 120" forcerange="-120 120"/>
    <motor name="left_shoulder_pitch" joint="left_shoulder_pitch" ctrlrange="-80 80" forcerange="-80 80"/>
    <motor name="left_shoulder_roll" joint="left_shoulder_roll" ctrlrange="-80 80" forcerange="-80 80"/>
    <motor name="left_shoulder_yaw" joint="left_shoulder_yaw" ctrlrange="-50 50" forcerange="-50 50"/>
    <motor name="left_elbow" joint="left_elbow" ctrlrange="-60 60" forcerange="-60 60"/>
    <motor name="left_wrist_yaw" joint="left_wrist_yaw" ctrlrange="-20 20" forcerange="-20 20"/>
    <motor name="left_wrist_pitch" joint="left_wrist_pitch" ctrlrange="-20 20" forcerange="-20 20"/>
    <motor name="left_hand" joint="left_hand" ctrlrange="-10 10" forcerange="-10 10"/>
    <motor name="right_shoulder_pitch" joint="right_shoulder_pitch" ctrlrange="-80 80" forcerange="-80 80"/>
    <motor name="right_shoulder_roll" joint="right_shoulder_roll" ctrlrange="-80 80" forcerange="-80 80"/>
    <motor name="right_shoulder_yaw" joint="right_shoulder_yaw" ctrlrange="-50 50" forcerange="-50 50"/>
    <motor name="right_elbow" joint="right_elbow" ctrlrange="-60 60" forcerange="-60 60"/>
    <motor name="right_wrist_yaw" joint="right_wrist_yaw" ctrlrange="-20 20" forcerange="-20 20"/>
    <motor name="right_wrist_pitch" joint="right_wrist_pitch" ctrlrange="-20 20" forcerange="-20 20"/>
    <motor name="right_hand" joint="right_hand" ctrlrange="-10 10" forcerange="-10 10"/>
    <motor name="chest_yaw" joint="chest_yaw" ctrlrange="-100 100" forcerange="-100 100"/>
    <motor name="chest_pitch" joint="chest_pitch" ctrlrange="-200 200" forcerange="-200 200"/>
    <motor name="head_yaw" joint="head_yaw" ctrlrange="-15 15" forcerange="-15 15"/>
    <motor name="head_pitch" joint="head_pitch" ctrlrange="-15 15" forcerange="-15 15"/>
  </actuator>

  <sensor>
    <framequat name="torso_quat" objtype="site" objname="torso"/>
    <gyro name="torso_gyro" site="torso"/>
    <accelerometer name="torso_accel" site="torso"/>
    <framequat name="pelvis_quat" objtype="site" objname="pelvis_imu"/>
    <gyro name="pelvis_gyro" site="pelvis_imu"/>
    <subtreecom name="com_pos" body="pelvis"/>
    <subtreelinvel name="com_vel" body="pelvis"/>
    <force name="left_ankle_force" site="left_ankle_ft"/>
    <torque name="left_ankle_torque" site="left_ankle_ft"/>
    <force name="right_ankle_force" site="right_ankle_ft"/>
    <torque name="right_ankle_torque" site="right_ankle_ft"/>
  </sensor>

  <keyframe>
    <!-- knees bent, CoM at (0, 0, 0.80) m midway between the soles; see README.md -->
    <key name="stand" qpos="-0.003362700531 0 0.7205007884 1 0 0 0 0 0 -0.3935666924 0.7750266173 -0.3814599249 0 0 0 -0.3935666924 0.7750266173 -0.3814599249 0 0 0 0 0 0.2617993878 0.1745329252 0 -0.5235987756 0 0 0.1745329252 0.2617993878 -0.1745329252 0 -0.5235987756 0 0 0.1745329252"/>
  </keyframe>
</mujoco>
