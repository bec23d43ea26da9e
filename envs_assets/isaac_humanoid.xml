<!--
  roska's IsaacGym-like humanoid (task `humanoid`, model "isaac"): written for roska from the
  published facts of IsaacGymEnvs' nv_humanoid.xml (21 motors and their gears, joint ranges, the
  joint classes' stiffness, damping and armature, the capsule body plan), not copied from it.

  Joint order (= IsaacGym's DOF order = action order), 21 hinges:
    abdomen_z abdomen_y abdomen_x
    right_hip_x right_hip_z right_hip_y right_knee right_ankle_y right_ankle_x
    left_hip_x left_hip_z left_hip_y left_knee left_ankle_y left_ankle_x
    right_shoulder1 right_shoulder2 right_elbow left_shoulder1 left_shoulder2 left_elbow
  Motors (ctrl -1..1) in the same order, gear = the joint's maximum torque in N m.
  Physics step 0.00555 s: the task steps it 3 times per env step (0.01665 s, about IsaacGym's
  dt 0.0166). The torso starts at 1.34 m, IsaacGym's start height (standing: about 1.29 m).
-->
<mujoco model="roska_isaac_humanoid">
  <compiler angle="degree" inertiafromgeom="true" autolimits="true"/>
  <option timestep="0.00555"/>
  <statistic extent="2" center="0 0 1"/>

  <default>
    <motor ctrlrange="-1 1"/>
    <default class="humanoid">
      <!-- condim 1 on the body, 3 on the floor: MuJoCo takes the larger, so foot-ground contacts
           have friction (1.0, IsaacGym's plane) and body-body contacts do not -->
      <geom type="capsule" condim="1" friction="1.0 0.05 0.05" solimp="0.9 0.99 0.003"
            solref="0.015 1" rgba="0.97 0.38 0.06 1"/>
      <joint type="hinge" damping="0.1" stiffness="5" armature="0.007" limited="true"
             solimplimit="0 0.99 0.01"/>
      <default class="small_joint">
        <joint damping="1" stiffness="2" armature="0.006"/>
      </default>
      <default class="big_joint">
        <joint damping="5" stiffness="10" armature="0.01"/>
      </default>
      <default class="bigger_stiff_joint">
        <joint damping="5" stiffness="20" armature="0.01"/>
      </default>
      <default class="big_stiff_joint">
        <joint damping="5" stiffness="20" armature="0.02"/>
      </default>
    </default>
  </default>

  <visual>
    <global offwidth="800" offheight="800"/>
    <quality shadowsize="2048"/>
  </visual>

  <asset>
    <texture name="sky" type="skybox" builtin="gradient" rgb1="0.4 0.6 0.8" rgb2="0 0 0" width="256" height="256"/>
    <texture name="ground" type="2d" builtin="checker" rgb1="0.2 0.3 0.4" rgb2="0.1 0.15 0.2" width="256" height="256"/>
    <material name="ground" texture="ground" texrepeat="1 1" texuniform="true" reflectance="0.2"/>
  </asset>

  <worldbody>
    <light directional="true" pos="0 0 5" dir="0 0 -1" diffuse="0.8 0.8 0.8"/>
    <geom name="floor" type="plane" size="0 0 0.25" material="ground" condim="3" friction="1 0.05 0.05"/>

    <body name="torso" pos="0 0 1.34" childclass="humanoid">
      <freejoint name="root"/>
      <geom name="chest" fromto="0 -0.07 0 0 0.07 0" size="0.07"/>
      <geom name="upper_waist" fromto="-0.01 -0.06 -0.12 -0.01 0.06 -0.12" size="0.06"/>
      <body name="head" pos="0 0 0.19">
        <geom name="head" type="sphere" size="0.09"/>
      </body>

      <body name="lower_waist" pos="-0.01 0 -0.26">
        <geom name="lower_waist" fromto="0 -0.06 0 0 0.06 0" size="0.06"/>
        <joint name="abdomen_z" pos="0 0 0.065" axis="0 0 1" range="-45 45" class="big_stiff_joint"/>
        <joint name="abdomen_y" pos="0 0 0.065" axis="0 1 0" range="-75 30" class="bigger_stiff_joint"/>
        <body name="pelvis" pos="0 0 -0.165">
          <joint name="abdomen_x" pos="0 0 0.1" axis="1 0 0" range="-35 35" class="big_joint"/>
          <geom name="butt" fromto="-0.02 -0.07 0 -0.02 0.07 0" size="0.09"/>

          <body name="right_thigh" pos="0 -0.1 -0.04">
            <joint name="right_hip_x" axis="1 0 0" range="-45 15" class="big_joint"/>
            <joint name="right_hip_z" axis="0 0 1" range="-60 35" class="big_joint"/>
            <joint name="right_hip_y" axis="0 1 0" range="-120 45" class="bigger_stiff_joint"/>
            <geom name="right_thigh" fromto="0 0 0 0 0.01 -0.34" size="0.06"/>
            <body name="right_shin" pos="0 0.01 -0.403">
              <joint name="right_knee" pos="0 0 0.02" axis="0 -1 0" range="-160 2"/>
              <geom name="right_shin" fromto="0 0 0 0 0 -0.3" size="0.049"/>
              <body name="right_foot" pos="0 0 -0.39">
                <joint name="right_ankle_y" pos="0 0 0.08" axis="0 1 0" range="-50 50" class="small_joint"/>
                <joint name="right_ankle_x" pos="0 0 0.08" axis="1 0 0.5" range="-50 50" class="small_joint"/>
                <geom name="right_foot_outer" fromto="-0.07 -0.02 0 0.14 -0.04 0" size="0.027"/>
                <geom name="right_foot_inner" fromto="-0.07 0 0 0.14 0.02 0" size="0.027"/>
              </body>
            </body>
          </body>

          <body name="left_thigh" pos="0 0.1 -0.04">
            <joint name="left_hip_x" axis="-1 0 0" range="-45 15" class="big_joint"/>
            <joint name="left_hip_z" axis="0 0 -1" range="-60 35" class="big_joint"/>
            <joint name="left_hip_y" axis="0 1 0" range="-120 45" class="bigger_stiff_joint"/>
            <geom name="left_thigh" fromto="0 0 0 0 -0.01 -0.34" size="0.06"/>
            <body name="left_shin" pos="0 -0.01 -0.403">
              <joint name="left_knee" pos="0 0 0.02" axis="0 -1 0" range="-160 2"/>
              <geom name="left_shin" fromto="0 0 0 0 0 -0.3" size="0.049"/>
              <body name="left_foot" pos="0 0 -0.39">
                <joint name="left_ankle_y" pos="0 0 0.08" axis="0 1 0" range="-50 50" class="small_joint"/>
                <joint name="left_ankle_x" pos="0 0 0.08" axis="1 0 0.5" range="-50 50" class="small_joint"/>
                <geom name="left_foot_outer" fromto="-0.07 0.02 0 0.14 0.04 0" size="0.027"/>
                <geom name="left_foot_inner" fromto="-0.07 0 0 0.14 -0.02 0" size="0.027"/>
              </body>
            </body>
          </body>
        </body>
      </body>

      <body name="right_upper_arm" pos="0 -0.17 0.06">
        <joint name="right_shoulder1" axis="2 1 1" range="-90 70" class="big_joint"/>
        <joint name="right_shoulder2" axis="0 -1 1" range="-90 70" class="big_joint"/>
        <geom name="right_upper_arm" fromto="0 0 0 0.16 -0.16 -0.16" size="0.04"/>
        <body name="right_lower_arm" pos="0.18 -0.18 -0.18">
          <joint name="right_elbow" axis="0 -1 1" range="-90 50" class="small_joint"/>
          <geom name="right_lower_arm" fromto="0.01 0.01 0.01 0.17 0.17 0.17" size="0.031"/>
          <body name="right_hand" pos="0.18 0.18 0.18">
            <geom name="right_hand" type="sphere" size="0.04"/>
          </body>
        </body>
      </body>

      <body name="left_upper_arm" pos="0 0.17 0.06">
        <joint name="left_shoulder1" axis="-2 1 -1" range="-90 70" class="big_joint"/>
        <joint name="left_shoulder2" axis="0 -1 -1" range="-90 70" class="big_joint"/>
        <geom name="left_upper_arm" fromto="0 0 0 0.16 0.16 -0.16" size="0.04"/>
        <body name="left_lower_arm" pos="0.18 0.18 -0.18">
          <joint name="left_elbow" axis="0 -1 -1" range="-90 50" class="small_joint"/>
          <geom name="left_lower_arm" fromto="0.01 -0.01 0.01 0.17 -0.17 0.17" size="0.031"/>
          <body name="left_hand" pos="0.18 -0.18 0.18">
            <geom name="left_hand" type="sphere" size="0.04"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <motor name="abdomen_z" joint="abdomen_z" gear="67.5"/>
    <motor name="abdomen_y" joint="abdomen_y" gear="67.5"/>
    <motor name="abdomen_x" joint="abdomen_x" gear="67.5"/>
    <motor name="right_hip_x" joint="right_hip_x" gear="45"/>
    <motor name="right_hip_z" joint="right_hip_z" gear="45"/>
    <motor name="right_hip_y" joint="right_hip_y" gear="135"/>
    <motor name="right_knee" joint="right_knee" gear="90"/>
    <motor name="right_ankle_y" joint="right_ankle_y" gear="22.5"/>
    <motor name="right_ankle_x" joint="right_ankle_x" gear="22.5"/>
    <motor name="left_hip_x" joint="left_hip_x" gear="45"/>
    <motor name="left_hip_z" joint="left_hip_z" gear="45"/>
    <motor name="left_hip_y" joint="left_hip_y" gear="135"/>
    <motor name="left_knee" joint="left_knee" gear="90"/>
    <motor name="left_ankle_y" joint="left_ankle_y" gear="22.5"/>
    <motor name="left_ankle_x" joint="left_ankle_x" gear="22.5"/>
    <motor name="right_shoulder1" joint="right_shoulder1" gear="67.5"/>
    <motor name="right_shoulder2" joint="right_shoulder2" gear="67.5"/>
    <motor name="right_elbow" joint="right_elbow" gear="45"/>
    <motor name="left_shoulder1" joint="left_shoulder1" gear="67.5"/>
    <motor name="left_shoulder2" joint="left_shoulder2" gear="67.5"/>
    <motor name="left_elbow" joint="left_elbow" gear="45"/>
  </actuator>
</mujoco>
