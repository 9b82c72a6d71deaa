<!--
  TaeMu-like biped for compliant-walk.
  Numbers the paper does not give are declared assumptions (docs/design.md, "Model assumptions"; README):
  legs straight: sole 0 m, ankle axis 0.09 m, knee 0.45 m, hip 0.81 m, head 1.41 m;
  hips 0.20 m apart; sole 0.25 m x 0.15 m with the ankle 0.10 m in front of the heel;
  trunk+pelvis 32.25 kg, each leg 15 kg (hip links 1.0 + 1.5, thigh 6.0, shank 4.0,
  ankle link 0.5, foot 2.0): 62.25 kg in all. Primitive geometry only.
  Only the sole contact spheres (and the sole box, 3 mm above the sole plane, for edges)
  collide; they touch geoms of conaffinity 1 (floor, terrain).
-->
<mujoco model="taemu_like">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.001" integrator="implicitfast"/>

  <default>
    <joint armature="0.05" damping="0.2" limited="true"/>
    <geom contype="0" conaffinity="0" density="0" rgba="0.7 0.7 0.75 1"/>
    <motor ctrllimited="true"/>
    <default class="contact">
      <geom contype="1" conaffinity="0" condim="3" friction="1 0.005 0.0001" rgba="0.2 0.2 0.2 1"/>
    </default>
  </default>

  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.35 0.4 0.45" rgb2="0.25 0.3 0.35"
             width="512" height="512"/>
    <material name="grid" texture="grid" texrepeat="8 8" reflectance="0.1"/>
  </asset>

  <worldbody>
    <light name="sun" pos="0 0 4" dir="0 0.3 -1" directional="true"/>
    <geom name="floor" type="plane" size="0 0 0.05" material="grid" contype="0" conaffinity="1"
          condim="3" friction="1 0.005 0.0001"/>

    <body name="trunk" pos="0 0 0.81">
      <freejoint name="root"/>
      <inertial pos="0 0 0.30" mass="32.25" diaginertia="1.243 1.122 0.430"/>
      <geom name="pelvis" type="box" size="0.10 0.16 0.06" pos="0 0 0.03" rgba="0.3 0.35 0.6 1"/>
      <geom name="torso" type="box" size="0.11 0.15 0.22" pos="0 0 0.30" rgba="0.3 0.35 0.6 1"/>
      <geom name="head" type="sphere" size="0.08" pos="0 0 0.52" rgba="0.8 0.8 0.85 1"/>
      <site name="imu" pos="0 0 0.25" size="0.01"/>

      <!-- left leg -->
      <body name="left_hip_yaw_link" pos="0 0.10 0">
        <joint name="left_hip_yaw" axis="0 0 1" range="-0.5 0.5"/>
        <inertial pos="0 0 0" mass="1.0" diaginertia="0.002 0.002 0.002"/>
        <body name="left_hip_roll_link">
          <joint name="left_hip_roll" axis="1 0 0" range="-0.6 0.6"/>
          <inertial pos="0 0 0" mass="1.5" diaginertia="0.003 0.003 0.003"/>
          <geom type="sphere" size="0.06"/>
          <body name="left_thigh">
            <joint name="left_hip_pitch" axis="0 1 0" range="-2.0 0.8"/>
            <inertial pos="0 0 -0.15" mass="6.0" diaginertia="0.07 0.07 0.012"/>
            <geom type="capsule" fromto="0 0 0 0 0 -0.36" size="0.06"/>
            <body name="left_shank" pos="0 0 -0.36">
              <joint name="left_knee" axis="0 1 0" range="-0.05 2.5"/>
              <inertial pos="0 0 -0.15" mass="4.0" diaginertia="0.045 0.045 0.006"/>
              <geom type="capsule" fromto="0 0 0 0 0 -0.36" size="0.05"/>
              <body name="left_ankle_link" pos="0 0 -0.36">
                <joint name="left_ankle_pitch" axis="0 1 0" range="-1.0 1.0"/>
                <inertial pos="0 0 0" mass="0.5" diaginertia="0.0005 0.0005 0.0005"/>
                <site name="left_ankle" size="0.01"/>
                <body name="left_foot">
                  <joint name="left_ankle_roll" axis="1 0 0" range="-0.5 0.5"/>
                  <inertial pos="0.025 0 -0.06" mass="2.0" diaginertia="0.004 0.012 0.014"/>
                  <geom name="left_sole" class="contact" type="box" size="0.125 0.075 0.015"
                        pos="0.025 0 -0.072"/>
                  <geom name="left_contact_front_left" class="contact" type="sphere" size="0.01" pos="0.15 0.075 -0.08"/>
                  <geom name="left_contact_front_right" class="contact" type="sphere" size="0.01" pos="0.15 -0.075 -0.08"/>
                  <geom name="left_contact_back_right" class="contact" type="sphere" size="0.01" pos="-0.10 -0.075 -0.08"/>
                  <geom name="left_contact_back_left" class="contact" type="sphere" size="0.01" pos="-0.10 0.075 -0.08"/>
                  <site name="left_sole_front_left" pos="0.15 0.075 -0.09" size="0.005"/>
                  <site name="left_sole_front_right" pos="0.15 -0.075 -0.09" size="0.005"/>
                  <site name="left_sole_back_right" pos="-0.10 -0.075 -0.09" size="0.005"/>
                  <site name="left_sole_back_left" pos="-0.10 0.075 -0.09" size="0.005"/>
                  <site name="left_sole_centre" pos="0.025 0 -0.09" size="0.005"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>

      <!-- right leg: the left leg mirrored in y -->
      <body name="right_hip_yaw_link" pos="0 -0.10 0">
        <joint name="right_hip_yaw" axis="0 0 1" range="-0.5 0.5"/>
        <inertial pos="0 0 0" mass="1.0" diaginertia="0.002 0.002 0.002"/>
        <body name="right_hip_roll_link">
          <joint name="right_hip_roll" axis="1 0 0" range="-0.6 0.6"/>
          <inertial pos="0 0 0" mass="1.5" diaginertia="0.003 0.003 0.003"/>
          <geom type="sphere" size="0.06"/>
          <body name="right_thigh">
            <joint name="right_hip_pitch" axis="0 1 0" range="-2.0 0.8"/>
            <inertial pos="0 0 -0.15" mass="6.0" diaginertia="0.07 0.07 0.012"/>
            <geom type="capsule" fromto="0 0 0 0 0 -0.36" size="0.06"/>
            <body name="right_shank" pos="0 0 -0.36">
              <joint name="right_knee" axis="0 1 0" range="-0.05 2.5"/>
              <inertial pos="0 0 -0.15" mass="4.0" diaginertia="0.045 0.045 0.006"/>
              <geom type="capsule" fromto="0 0 0 0 0 -0.36" size="0.05"/>
              <body name="right_ankle_link" pos="0 0 -0.36">
                <joint name="right_ankle_pitch" axis="0 1 0" range="-1.0 1.0"/>
                <inertial pos="0 0 0" mass="0.5" diaginertia="0.0005 0.0005 0.0005"/>
                <site name="right_ankle" size="0.01"/>
                <body name="right_foot">
                  <joint name="right_ankle_roll" axis="1 0 0" range="-0.5 0.5"/>
                  <inertial pos="0.025 0 -0.06" mass="2.0" diaginertia="0.004 0.012 0.014"/>
                  <geom name="right_sole" class="contact" type="box" size="0.125 0.075 0.015"
                        pos="0.025 0 -0.072"/>
                  <geom name="right_contact_front_left" class="contact" type="sphere" size="0.01" pos="0.15 0.075 -0.08"/>
                  <geom name="right_contact_front_right" class="contact" type="sphere" size="0.01" pos="0.15 -0.075 -0.08"/>
                  <geom name="right_contact_back_right" class="contact" type="sphere" size="0.01" pos="-0.10 -0.075 -0.08"/>
                  <geom name="right_contact_back_left" class="contact" type="sphere" size="0.01" pos="-0.10 0.075 -0.08"/>
                  <site name="right_sole_front_left" pos="0.15 0.075 -0.09" size="0.005"/>
                  <site name="right_sole_front_right" pos="0.15 -0.075 -0.09" size="0.005"/>
                  <site name="right_sole_back_right" pos="-0.10 -0.075 -0.09" size="0.005"/>
                  <site name="right_sole_back_left" pos="-0.10 0.075 -0.09" size="0.005"/>
                  <site name="right_sole_centre" pos="0.025 0 -0.09" size="0.005"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <equality>
    <!-- the walking experiments lock both hip-yaw ("pelvis") joints; the plant can disable these -->
    <joint name="lock_left_hip_yaw" joint1="left_hip_yaw" polycoef="0 0 0 0 0"/>
    <joint name="lock_right_hip_yaw" joint1="right_hip_yaw" polycoef="0 0 0 0 0"/>
  </equality>

  <keyframe>
    <!-- standing in double support: feet 0.30 m apart (the static gait's step width), soles
         flat on z = 0, CoM 0.76 m above them (compliant_walk.sim.standing_pose computes it) -->
    <key name="stand" qpos="-0.023789 0.000000 0.747556 1.000000 0.000000 0.000000 0.000000 0.000000 0.075893 -0.411189 0.826051 -0.414862 -0.075893 0.000000 -0.075893 -0.411189 0.826051 -0.414862 0.075893"/>
  </keyframe>

  <actuator>
    <motor name="left_hip_yaw_motor" joint="left_hip_yaw" ctrlrange="-300 300"/>
    <motor name="left_hip_roll_motor" joint="left_hip_roll" ctrlrange="-300 300"/>
    <motor name="left_hip_pitch_motor" joint="left_hip_pitch" ctrlrange="-300 300"/>
    <motor name="left_knee_motor" joint="left_knee" ctrlrange="-300 300"/>
    <motor name="left_ankle_pitch_motor" joint="left_ankle_pitch" ctrlrange="-200 200"/>
    <motor name="left_ankle_roll_motor" joint="left_ankle_roll" ctrlrange="-100 100"/>
    <motor name="right_hip_yaw_motor" joint="right_hip_yaw" ctrlrange="-300 300"/>
    <motor name="right_hip_roll_motor" joint="right_hip_roll" ctrlrange="-300 300"/>
    <motor name="right_hip_pitch_motor" joint="right_hip_pitch" ctrlrange="-300 300"/>
    <motor name="right_knee_motor" joint="right_knee" ctrlrange="-300 300"/>
    <motor name="right_ankle_pitch_motor" joint="right_ankle_pitch" ctrlrange="-200 200"/>
    <motor name="right_ankle_roll_motor" joint="right_ankle_roll" ctrlrange="-100 100"/>
  </actuator>

  <sensor>
    <framequat name="imu_quat" objtype="site" objname="imu"/>
    <gyro name="imu_gyro" site="imu"/>
    <jointpos name="left_hip_yaw_pos" joint="left_hip_yaw"/>
    <jointpos name="left_hip_roll_pos" joint="left_hip_roll"/>
    <jointpos name="left_hip_pitch_pos" joint="left_hip_pitch"/>
    <jointpos name="left_knee_pos" joint="left_knee"/>
    <jointpos name="left_ankle_pitch_pos" joint="left_ankle_pitch"/>
    <jointpos name="left_ankle_roll_pos" joint="left_ankle_roll"/>
    <jointpos name="right_hip_yaw_pos" joint="right_hip_yaw"/>
    <jointpos name="right_hip_roll_pos" joint="right_hip_roll"/>
    <jointpos name="right_hip_pitch_pos" joint="right_hip_pitch"/>
    <jointpos name="right_knee_pos" joint="right_knee"/>
    <jointpos name="right_ankle_pitch_pos" joint="right_ankle_pitch"/>
    <jointpos name="right_ankle_roll_pos" joint="right_ankle_roll"/>
    <jointvel name="left_hip_yaw_vel" joint="left_hip_yaw"/>
    <jointvel name="left_hip_roll_vel" joint="left_hip_roll"/>
    <jointvel name="left_hip_pitch_vel" joint="left_hip_pitch"/>
    <jointvel name="left_knee_vel" joint="left_knee"/>
    <jointvel name="left_ankle_pitch_vel" joint="left_ankle_pitch"/>
    <jointvel name="left_ankle_roll_vel" joint="left_ankle_roll"/>
    <jointvel name="right_hip_yaw_vel" joint="right_hip_yaw"/>
    <jointvel name="right_hip_roll_vel" joint="right_hip_roll"/>
    <jointvel name="right_hip_pitch_vel" joint="right_hip_pitch"/>
    <jointvel name="right_knee_vel" joint="right_knee"/>
    <jointvel name="right_ankle_pitch_vel" joint="right_ankle_pitch"/>
    <jointvel name="right_ankle_roll_vel" joint="right_ankle_roll"/>
    <actuatorfrc name="left_hip_yaw_torque" actuator="left_hip_yaw_motor"/>
    <actuatorfrc name="left_hip_roll_torque" actuator="left_hip_roll_motor"/>
    <actuatorfrc name="left_hip_pitch_torque" actuator="left_hip_pitch_motor"/>
    <actuatorfrc name="left_knee_torque" actuator="left_knee_motor"/>
    <actuatorfrc name="left_ankle_pitch_torque" actuator="left_ankle_pitch_motor"/>
    <actuatorfrc name="left_ankle_roll_torque" actuator="left_ankle_roll_motor"/>
    <actuatorfrc name="right_hip_yaw_torque" actuator="right_hip_yaw_motor"/>
    <actuatorfrc name="right_hip_roll_torque" actuator="right_hip_roll_motor"/>
    <actuatorfrc name="right_hip_pitch_torque" actuator="right_hip_pitch_motor"/>
    <actuatorfrc name="right_knee_torque" actuator="right_knee_motor"/>
    <actuatorfrc name="right_ankle_pitch_torque" actuator="right_ankle_pitch_motor"/>
    <actuatorfrc name="right_ankle_roll_torque" actuator="right_ankle_roll_motor"/>
  </sensor>
</mujoco>
