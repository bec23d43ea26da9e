<!--
  roska's Allegro-like hand: a 16-DoF, four-finger right hand built only from primitive geoms.
  Written for roska (our own model, no third-party meshes or files). Link lengths and joint
  limits follow the published Allegro Hand v4 kinematics (fingers: 0.0164 / 0.054 / 0.0384 /
  0.0267 m between joints, 0.0435 m finger spacing; thumb: 0.0177 / 0.0514 / 0.0423 m);
  position actuators with IsaacGymEnvs' AllegroHand drive (stiffness 3, damping 0.1, effort 0.5).

  Hand frame (body "allegro:palm"): fingers along +z, the palm faces +x, the index finger is at
  +y. The mount turns it palm up with the fingers pointing along world -y, as in IsaacGymEnvs.
  Joint order (= action order): index 0-3, middle 4-7, ring 8-11, thumb 12-15.
-->
<mujoco model="roska_allegro_hand">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.002" integrator="implicitfast" cone="elliptic" impratio="2"/>
  <size memory="8M"/>

  <visual>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.6 0.6 0.6"/>
    <quality shadowsize="2048"/>
  </visual>

  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.22 0.26 0.3" rgb2="0.16 0.19 0.22"
             width="256" height="256"/>
    <material name="floor" texture="grid" texrepeat="8 8" reflectance="0.1"/>
    <material name="link" rgba="0.12 0.12 0.13 1"/>
    <material name="joint" rgba="0.55 0.57 0.6 1"/>
    <material name="tip" rgba="0.92 0.92 0.9 1"/>
    <material name="palm" rgba="0.16 0.16 0.18 1"/>
  </asset>

  <default>
    <default class="allegro">
      <joint type="hinge" damping="0.1" armature="0.001" frictionloss="0.01"/>
      <position kp="3" forcerange="-0.5 0.5"/>
      <geom material="link" friction="1 0.005 0.0001" condim="3" contype="1" conaffinity="1"
            density="1200"/>
      <default class="tip">
        <geom type="sphere" size="0.012" material="tip" friction="1.2 0.01 0.0002" condim="4"/>
      </default>
      <default class="knuckle">
        <geom type="box" size="0.0098 0.0098 0.0082" material="joint"/>
      </default>
    </default>
  </default>

  <worldbody>
    <light name="key" pos="0.4 -0.6 1.6" dir="-0.3 0.4 -1" diffuse="0.7 0.7 0.7" castshadow="true"/>
    <geom name="floor" type="plane" size="1.5 1.5 0.1" material="floor"/>

    <body name="allegro:mount" pos="0 0 0.5" xyaxes="0 0 1 -1 0 0">
      <!-- a wrist stub behind the palm (not a joint, for looks and a collision-free base) -->
      <geom name="wrist" type="cylinder" size="0.03 0.04" pos="-0.009 0 -0.135" material="joint"
            contype="0" conaffinity="0" mass="0.2"/>
      <body name="allegro:palm" childclass="allegro">
        <geom name="palm" type="box" pos="-0.0093 0 -0.0475" size="0.0204 0.0565 0.0475"
              material="palm"/>

        <!-- index finger (joints 0-3) -->
        <body name="allegro:index_base" pos="0 0.0435 -0.001542" euler="-0.0873 0 0">
          <joint name="joint_0" axis="1 0 0" range="-0.47 0.47"/>
          <geom class="knuckle" pos="0 0 0.0082"/>
          <body name="allegro:index_proximal" pos="0 0 0.0164">
            <joint name="joint_1" axis="0 1 0" range="-0.196 1.61"/>
            <geom type="box" size="0.0098 0.0098 0.027" pos="0 0 0.027"/>
            <body name="allegro:index_middle" pos="0 0 0.054">
              <joint name="joint_2" axis="0 1 0" range="-0.174 1.709"/>
              <geom type="box" size="0.0098 0.0098 0.0192" pos="0 0 0.0192"/>
              <body name="allegro:index_distal" pos="0 0 0.0384">
                <joint name="joint_3" axis="0 1 0" range="-0.227 1.618"/>
                <geom type="box" size="0.0098 0.0098 0.01335" pos="0 0 0.01335"/>
                <body name="allegro:index_tip" pos="0 0 0.0267">
                  <geom name="index_tip" class="tip"/>
                </body>
              </body>
            </body>
          </body>
        </body>

        <!-- middle finger (joints 4-7) -->
        <body name="allegro:middle_base" pos="0 0 0.0007">
          <joint name="joint_4" axis="1 0 0" range="-0.47 0.47"/>
          <geom class="knuckle" pos="0 0 0.0082"/>
          <body name="allegro:middle_proximal" pos="0 0 0.0164">
            <joint name="joint_5" axis="0 1 0" range="-0.196 1.61"/>
            <geom type="box" size="0.0098 0.0098 0.027" pos="0 0 0.027"/>
            <body name="allegro:middle_middle" pos="0 0 0.054">
              <joint name="joint_6" axis="0 1 0" range="-0.174 1.709"/>
              <geom type="box" size="0.0098 0.0098 0.0192" pos="0 0 0.0192"/>
              <body name="allegro:middle_distal" pos="0 0 0.0384">
                <joint name="joint_7" axis="0 1 0" range="-0.227 1.618"/>
                <geom type="box" size="0.0098 0.0098 0.01335" pos="0 0 0.01335"/>
                <body name="allegro:middle_tip" pos="0 0 0.0267">
                  <geom name="middle_tip" class="tip"/>
                </body>
              </body>
            </body>
          </body>
        </body>

        <!-- ring finger (joints 8-11) -->
        <body name="allegro:ring_base" pos="0 -0.0435 -0.001542" euler="0.0873 0 0">
          <joint name="joint_8" axis="1 0 0" range="-0.47 0.47"/>
          <geom class="knuckle" pos="0 0 0.0082"/>
          <body name="allegro:ring_proximal" pos="0 0 0.0164">
            <joint name="joint_9" axis="0 1 0" range="-0.196 1.61"/>
            <geom type="box" size="0.0098 0.0098 0.027" pos="0 0 0.027"/>
            <body name="allegro:ring_middle" pos="0 0 0.054">
              <joint name="joint_10" axis="0 1 0" range="-0.174 1.709"/>
              <geom type="box" size="0.0098 0.0098 0.0192" pos="0 0 0.0192"/>
              <body name="allegro:ring_distal" pos="0 0 0.0384">
                <joint name="joint_11" axis="0 1 0" range="-0.227 1.618"/>
                <geom type="box" size="0.0098 0.0098 0.01335" pos="0 0 0.01335"/>
                <body name="allegro:ring_tip" pos="0 0 0.0267">
                  <geom name="ring_tip" class="tip"/>
                </body>
              </body>
            </body>
          </body>
        </body>

        <!-- thumb (joints 12-15): leaves the palm's index-side edge near the wrist. joint_12
             swings it about the palm's long axis from the palm plane to the palm's front
             (opposition), joint_13 tilts it towards the fingers, joints 14-15 curl it. -->
        <body name="allegro:thumb_base" pos="0.002 0.046 -0.078" xyaxes="0 0 1 1 0 0">
          <joint name="joint_12" axis="-1 0 0" range="0.263 1.396"/>
          <geom class="knuckle" pos="0 0 0.008"/>
          <body name="allegro:thumb_rotator" pos="0 0 0.016">
            <joint name="joint_13" axis="0 1 0" range="-0.105 1.163"/>
            <geom type="box" size="0.0098 0.0098 0.00885" pos="0 0 0.00885"/>
            <body name="allegro:thumb_proximal" pos="0 0 0.0177">
              <joint name="joint_14" axis="0 1 0" range="-0.189 1.644"/>
              <geom type="box" size="0.0098 0.0098 0.0257" pos="0 0 0.0257"/>
              <body name="allegro:thumb_distal" pos="0 0 0.0514">
                <joint name="joint_15" axis="0 1 0" range="-0.162 1.719"/>
                <geom type="box" size="0.0098 0.0098 0.02115" pos="0 0 0.02115"/>
                <body name="allegro:thumb_tip" pos="0 0 0.0423">
                  <geom name="thumb_tip" class="tip"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>

    <!-- the manipulated cube (6 cm, coloured faces) and the goal ghost (mocap, no collision) -->
    <body name="object" pos="0 0.045 0.565">
      <freejoint name="object:joint"/>
      <geom name="object" type="box" size="0.03 0.03 0.03" rgba="0.9 0.9 0.88 1" density="400"
            friction="1 0.005 0.0001" condim="4"/>
      <geom name="object:px" type="box" size="0.0006 0.021 0.021" pos="0.0301 0 0" rgba="0.85 0.15 0.15 1" contype="0" conaffinity="0" mass="0"/>
      <geom name="object:nx" type="box" size="0.0006 0.021 0.021" pos="-0.0301 0 0" rgba="0.1 0.75 0.8 1" contype="0" conaffinity="0" mass="0"/>
      <geom name="object:py" type="box" size="0.021 0.0006 0.021" pos="0 0.0301 0" rgba="0.15 0.7 0.2 1" contype="0" conaffinity="0" mass="0"/>
      <geom name="object:ny" type="box" size="0.021 0.0006 0.021" pos="0 -0.0301 0" rgba="0.8 0.2 0.75 1" contype="0" conaffinity="0" mass="0"/>
      <geom name="object:pz" type="box" size="0.021 0.021 0.0006" pos="0 0 0.0301" rgba="0.15 0.3 0.85 1" contype="0" conaffinity="0" mass="0"/>
      <geom name="object:nz" type="box" size="0.021 0.021 0.0006" pos="0 0 -0.0301" rgba="0.95 0.85 0.15 1" contype="0" conaffinity="0" mass="0"/>
            contype="0" conaffinity="0" mass="0"/>
    </body>
    <body name="goal" mocap="true" pos="0 0.045 0.66">
      <geom name="goal" type="box" size="0.03 0.03 0.03" rgba="0.9 0.9 0.88 0.3"
            contype="0" conaffinity="0" group="2"/>
      <geom name="goal:px" type="box" size="0.0006 0.021 0.021" pos="0.0301 0 0" rgba="0.85 0.15 0.15 0.5" contype="0" conaffinity="0" mass="0" group="2"/>
      <geom name="goal:nx" type="box" size="0.0006 0.021 0.021" pos="-0.0301 0 0" rgba="0.1 0.75 0.8 0.5" contype="0" conaffinity="0" mass="0" group="2"/>
      <geom name="goal:py" type="box" size="0.021 0.0006 0.021" pos="0 0.0301 0" rgba="0.15 0.7 0.2 0.5" contype="0" conaffinity="0" mass="0" group="2"/>
      <geom name="goal:ny" type="box" size="0.021 0.0006 0.021" pos="0 -0.0301 0" rgba="0.8 0.2 0.75 0.5" contype="0" conaffinity="0" mass="0" group="2"/>
      <geom name="goal:pz" type="box" size="0.021 0.021 0.0006" pos="0 0 0.0301" rgba="0.15 0.3 0.85 0.5" contype="0" conaffinity="0" mass="0" group="2"/>
      <geom name="goal:nz" type="box" size="0.021 0.021 0.0006" pos="0 0 -0.0301" rgba="0.95 0.85 0.15 0.5" contype="0" conaffinity="0" mass="0" group="2"/>
            contype="0" conaffinity="0" group="2"/>
    </body>
  </worldbody>

  <contact>
    <exclude body1="allegro:palm" body2="allegro:thumb_rotator"/>
    <exclude body1="allegro:palm" body2="allegro:index_proximal"/>
    <exclude body1="allegro:palm" body2="allegro:middle_proximal"/>
    <exclude body1="allegro:palm" body2="allegro:ring_proximal"/>
  </contact>

  <actuator>
    <position name="a_joint_0" class="allegro" joint="joint_0" ctrlrange="-0.47 0.47"/>
    <position name="a_joint_1" class="allegro" joint="joint_1" ctrlrange="-0.196 1.61"/>
    <position name="a_joint_2" class="allegro" joint="joint_2" ctrlrange="-0.174 1.709"/>
    <position name="a_joint_3" class="allegro" joint="joint_3" ctrlrange="-0.227 1.618"/>
    <position name="a_joint_4" class="allegro" joint="joint_4" ctrlrange="-0.47 0.47"/>
    <position name="a_joint_5" class="allegro" joint="joint_5" ctrlrange="-0.196 1.61"/>
    <position name="a_joint_6" class="allegro" joint="joint_6" ctrlrange="-0.174 1.709"/>
    <position name="a_joint_7" class="allegro" joint="joint_7" ctrlrange="-0.227 1.618"/>
    <position name="a_joint_8" class="allegro" joint="joint_8" ctrlrange="-0.47 0.47"/>
    <position name="a_joint_9" class="allegro" joint="joint_9" ctrlrange="-0.196 1.61"/>
    <position name="a_joint_10" class="allegro" joint="joint_10" ctrlrange="-0.174 1.709"/>
    <position name="a_joint_11" class="allegro" joint="joint_11" ctrlrange="-0.227 1.618"/>
    <position name="a_joint_12" class="allegro" joint="joint_12" ctrlrange="0.263 1.396"/>
    <position name="a_joint_13" class="allegro" joint="joint_13" ctrlrange="-0.105 1.163"/>
    <position name="a_joint_14" class="allegro" joint="joint_14" ctrlrange="-0.189 1.644"/>
    <position name="a_joint_15" class="allegro" joint="joint_15" ctrlrange="-0.162 1.719"/>
  </actuator>
</mujoco>
