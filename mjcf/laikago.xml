<!--
  Unitree Laikago for MuJoCo and MJX, written from published facts:
  link masses and inertias of the URDF shipped with PyBullet, joint limits and torque limits of
  Unitree's description, the PD gains used with PyBullet (kp 220; kd 0.3 abduction, 2 hip/knee,
  here as joint damping). Total mass 25.39 kg.

  Motor-angle convention (the same as Unitree's): every motor angle is the MuJoCo joint angle.
    abduction: axis +x; positive moves the foot to the robot's left.
    hip:       axis +y; positive swings the leg backwards (foot towards -x).
    knee:      axis +y; always negative (the knee bends backwards); 0 is a straight leg.
  Default standing pose: (abduction, hip, knee) = (0, 0.67, -1.25) for every leg.
  Joint order everywhere: FR, FL, RR, RL; per leg abduction, hip, knee (pixels2legs.robot).

  Only the four foot spheres collide (with the ground); every other geom is visual.
  Pillars, walls and cliffs are detected from geometry, not by simulated contacts.

  Solver: Newton with 1 iteration and 5 line-search iterations; Euler with implicit joint
  damping off (the damping is small enough to integrate explicitly, as in MuJoCo Playground's
  MJX quadrupeds). Joint armature 0.01 stands for the motors' reflected rotor inertia.
  Chosen by measurement, the 1500-step open-loop trot of tests/test_physics.py on a CPU:
    iterations/ls  MJX forward (m)  MuJoCo C forward (m)  MJX-C trunk gap at 200 steps
    1/2            1.232            0.384                 163 mm
    1/4            1.232            1.265                 1.8 mm
    1/5            1.232            1.232                 < 0.01 mm
    2/6            1.248            1.248                 < 0.01 mm
    4/8            1.221            1.221                 < 0.01 mm
  MJX gives the same trajectory with 2, 4 or 5 line-search iterations; C needs 5 to match it.
  More solver iterations change nothing that matters and cost time per step, so 1/5.
  GPU speed of this setting: docs/benchmarks.md (python -m pixels2legs.bench physics).
-->
<mujoco model="laikago">
  <compiler angle="degree" autolimits="true"/>
  <option timestep="0.002" iterations="1" ls_iterations="5" integrator="Euler">
    <flag eulerdamp="disable"/>
  </option>

  <default>
    <default class="laikago">
      <geom contype="0" conaffinity="0" group="2" material="body"/>
      <joint type="hinge" armature="0.01"/>
      <position kp="220" inheritrange="1"/>
      <default class="abduction">
        <joint axis="1 0 0" damping="0.3"/>
        <position forcerange="-20 20"/>
      </default>
      <default class="hip">
        <joint axis="0 1 0" damping="2" range="-30 225"/>
        <position forcerange="-55 55"/>
      </default>
      <default class="knee">
        <joint axis="0 1 0" damping="2" range="-159 -35"/>
        <position forcerange="-55 55"/>
      </default>
      <default class="visual">
        <geom contype="0" conaffinity="0"/>
      </default>
      <default class="foot">
        <geom type="sphere" size="0.0265" contype="1" conaffinity="1" condim="3"
              friction="0.8 0.02 0.01" group="1" material="foot"/>
      </default>
    </default>
  </default>

  <asset>
    <material name="body" rgba="0.25 0.25 0.28 1"/>
    <material name="foot" rgba="0.1 0.1 0.1 1"/>
  </asset>

  <worldbody>
    <body name="trunk" pos="0 0 0.43" childclass="laikago">
      <freejoint name="root"/>
      <inertial pos="0 0 0" mass="13.7" diaginertia="0.073 0.251 0.254"/>
      <geom name="trunk" class="visual" type="box" size="0.28 0.085 0.095"/>
      <site name="imu" pos="0 0 0" size="0.01"/>
      <!-- head mount of the depth camera: rays start here; +x of the site looks ahead -->
      <site name="head" pos="0.29 0 0.05" size="0.01"/>
      <camera name="head" pos="0.29 0 0.05" xyaxes="0 -1 0 0 0 1" fovy="60"/>
      <camera name="track" mode="trackcom" pos="0 -2.2 0.8" xyaxes="1 0 0 0 0.34 0.94"/>
      <body name="FR_hip" pos="0.21 -0.08 0">
        <inertial pos="0 -0.02 0" mass="1.095" diaginertia="0.0011 0.0018 0.0011"/>
        <joint name="FR_abduction" class="abduction" range="-60 50"/>
        <geom class="visual" type="cylinder" size="0.045 0.04" pos="0 -0.02 0" zaxis="0 1 0"/>
        <body name="FR_thigh" pos="0 -0.037 0">
          <inertial pos="0 0 -0.03" mass="1.527" diaginertia="0.0073 0.0076 0.0012"/>
          <joint name="FR_hip" class="hip"/>
          <geom class="visual" type="capsule" size="0.025" fromto="0 0 0 0 0 -0.25"/>
          <body name="FR_calf" pos="0 0 -0.25">
            <inertial pos="0 0 -0.1" mass="0.241" diaginertia="0.0013 0.0013 0.00004"/>
            <joint name="FR_knee" class="knee"/>
            <geom class="visual" type="capsule" size="0.015" fromto="0 0 0 0 0 -0.25"/>
            <body name="FR_foot" pos="0 0 -0.25">
              <inertial pos="0 0 0" mass="0.06" diaginertia="0.00002 0.00002 0.00002"/>
              <geom name="FR_foot" class="foot"/>
            </body>
          </body>
        </body>
      </body>
      <body name="FL_hip" pos="0.21 0.08 0">
        <inertial pos="0 0.02 0" mass="1.095" diaginertia="0.0011 0.0018 0.0011"/>
        <joint name="FL_abduction" class="abduction" range="-50 60"/>
        <geom class="visual" type="cylinder" size="0.045 0.04" pos="0 0.02 0" zaxis="0 1 0"/>
        <body name="FL_thigh" pos="0 0.037 0">
          <inertial pos="0 0 -0.03" mass="1.527" diaginertia="0.0073 0.0076 0.0012"/>
          <joint name="FL_hip" class="hip"/>
          <geom class="visual" type="capsule" size="0.025" fromto="0 0 0 0 0 -0.25"/>
          <body name="FL_calf" pos="0 0 -0.25">
            <inertial pos="0 0 -0.1" mass="0.241" diaginertia="0.0013 0.0013 0.00004"/>
            <joint name="FL_knee" class="knee"/>
            <geom class="visual" type="capsule" size="0.015" fromto="0 0 0 0 0 -0.25"/>
            <body name="FL_foot" pos="0 0 -0.25">
              <inertial pos="0 0 0" mass="0.06" diaginertia="0.00002 0.00002 0.00002"/>
              <geom name="FL_foot" class="foot"/>
            </body>
          </body>
        </body>
      </body>
      <body name="RR_hip" pos="-0.21 -0.08 0">
        <inertial pos="0 -0.02 0" mass="1.095" diaginertia="0.0011 0.0018 0.0011"/>
        <joint name="RR_abduction" class="abduction" range="-60 50"/>
        <geom class="visual" type="cylinder" size="0.045 0.04" pos="0 -0.02 0" zaxis="0 1 0"/>
        <body name="RR_thigh" pos="0 -0.037 0">
          <inertial pos="0 0 -0.03" mass="1.527" diaginertia="0.0073 0.0076 0.0012"/>
          <joint name="RR_hip" class="hip"/>
          <geom class="visual" type="capsule" size="0.025" fromto="0 0 0 0 0 -0.25"/>
          <body name="RR_calf" pos="0 0 -0.25">
            <inertial pos="0 0 -0.1" mass="0.241" diaginertia="0.0013 0.0013 0.00004"/>
            <joint name="RR_knee" class="knee"/>
            <geom class="visual" type="capsule" size="0.015" fromto="0 0 0 0 0 -0.25"/>
            <body name="RR_foot" pos="0 0 -0.25">
              <inertial pos="0 0 0" mass="0.06" diaginertia="0.00002 0.00002 0.00002"/>
              <geom name="RR_foot" class="foot"/>
            </body>
          </body>
        </body>
      </body>
      <body name="RL_hip" pos="-0.21 0.08 0">
        <inertial pos="0 0.02 0" mass="1.095" diaginertia="0.0011 0.0018 0.0011"/>
        <joint name="RL_abduction" class="abduction" range="-50 60"/>
        <geom class="visual" type="cylinder" size="0.045 0.04" pos="0 0.02 0" zaxis="0 1 0"/>
        <body name="RL_thigh" pos="0 0.037 0">
          <inertial pos="0 0 -0.03" mass="1.527" diaginertia="0.0073 0.0076 0.0012"/>
          <joint name="RL_hip" class="hip"/>
          <geom class="visual" type="capsule" size="0.025" fromto="0 0 0 0 0 -0.25"/>
          <body name="RL_calf" pos="0 0 -0.25">
            <inertial pos="0 0 -0.1" mass="0.241" diaginertia="0.0013 0.0013 0.00004"/>
            <joint name="RL_knee" class="knee"/>
            <geom class="visual" type="capsule" size="0.015" fromto="0 0 0 0 0 -0.25"/>
            <body name="RL_foot" pos="0 0 -0.25">
              <inertial pos="0 0 0" mass="0.06" diaginertia="0.00002 0.00002 0.00002"/>
              <geom name="RL_foot" class="foot"/>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <position name="FR_abduction" joint="FR_abduction" class="abduction"/>
    <position name="FR_hip" joint="FR_hip" class="hip"/>
    <position name="FR_knee" joint="FR_knee" class="knee"/>
    <position name="FL_abduction" joint="FL_abduction" class="abduction"/>
    <position name="FL_hip" joint="FL_hip" class="hip"/>
    <position name="FL_knee" joint="FL_knee" class="knee"/>
    <position name="RR_abduction" joint="RR_abduction" class="abduction"/>
    <position name="RR_hip" joint="RR_hip" class="hip"/>
    <position name="RR_knee" joint="RR_knee" class="knee"/>
    <position name="RL_abduction" joint="RL_abduction" class="abduction"/>
    <position name="RL_hip" joint="RL_hip" class="hip"/>
    <position name="RL_knee" joint="RL_knee" class="knee"/>
  </actuator>

  <sensor>
    <gyro name="imu_gyro" site="imu"/>
    <accelerometer name="imu_accelerometer" site="imu"/>
    <framequat name="imu_orientation" objtype="site" objname="imu"/>
  </sensor>
</mujoco>
