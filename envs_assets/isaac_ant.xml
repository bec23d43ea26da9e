<!--
  roska's IsaacGym-like ant (task `ant`, model "isaac"): written for roska from the published
  facts of IsaacGymEnvs' nv_ant.xml (gears, ranges, joint and geom properties), not copied from it.

  Four legs of two capsules each around a sphere torso. Joint order (= IsaacGym's DOF order =
  action order): hip_1 ankle_1 hip_2 ankle_2 hip_3 ankle_3 hip_4 ankle_4, legs 1-4 at
  (+x +y), (-x +y), (-x -y), (+x -y). Each ankle bends its foot down between 30 and 100 degrees
  (positive angles on legs 1 and 4, negative on legs 2 and 3, whose axes point the other way).
  Physics step 0.00555 s: the task steps it 3 times per env step (0.01665 s, about IsaacGym's dt
  0.0166). IsaacGym splits its step into 2 PhysX substeps; MuJoCo's 0.0083 s steps let this light
  (0.9 kg), strong (15 N m) ant diverge now and then under bang-bang actions, 0.00555 s did not.
-->
<mujoco model="roska_isaac_ant">
  <compiler angle="degree" inertiafromgeom="true" autolimits="true"/>
  <option timestep="0.00555"/>

  <default>
    <joint type="hinge" armature="0.01" damping="0.1" limited="true"/>
    <!-- conaffinity 0: the legs collide with the floor only (IsaacGym creates the ant with
         self-collisions filtered out) -->
    <geom type="capsule" size="0.08" condim="3" density="5" friction="1.5 0.1 0.1" margin="0.01"
          contype="1" conaffinity="0" rgba="0.97 0.38 0.06 1"/>
    <motor ctrlrange="-1 1" gear="15"/>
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
    <geom name="floor" type="plane" size="0 0 0.25" material="ground" conaffinity="1" condim="3"/>

    <body name="torso" pos="0 0 0.55">
      <freejoint name="root"/>
      <geom name="torso_geom" type="sphere" size="0.25"/>
      <geom name="hip_geom_1" fromto="0 0 0 0.2 0.2 0"/>
      <geom name="hip_geom_2" fromto="0 0 0 -0.2 0.2 0"/>
      <geom name="hip_geom_3" fromto="0 0 0 -0.2 -0.2 0"/>
      <geom name="hip_geom_4" fromto="0 0 0 0.2 -0.2 0"/>

      <body name="leg_1" pos="0.2 0.2 0">
        <joint name="hip_1" axis="0 0 1" range="-40 40"/>
        <geom name="leg_geom_1" fromto="0 0 0 0.2 0.2 0"/>
        <body name="foot_1" pos="0.2 0.2 0">
          <joint name="ankle_1" axis="-1 1 0" range="30 100"/>
          <geom name="foot_geom_1" fromto="0 0 0 0.4 0.4 0"/>
        </body>
      </body>
      <body name="leg_2" pos="-0.2 0.2 0">
        <joint name="hip_2" axis="0 0 1" range="-40 40"/>
        <geom name="leg_geom_2" fromto="0 0 0 -0.2 0.2 0"/>
        <body name="foot_2" pos="-0.2 0.2 0">
          <joint name="ankle_2" axis="1 1 0" range="-100 -30"/>
          <geom name="foot_geom_2" fromto="0 0 0 -0.4 0.4 0"/>
        </body>
      </body>
      <body name="leg_3" pos="-0.2 -0.2 0">
        <joint name="hip_3" axis="0 0 1" range="-40 40"/>
        <geom name="leg_geom_3" fromto="0 0 0 -0.2 -0.2 0"/>
        <body name="foot_3" pos="-0.2 -0.2 0">
          <joint name="ankle_3" axis="-1 1 0" range="-100 -30"/>
          <geom name="foot_geom_3" fromto="0 0 0 -0.4 -0.4 0"/>
        </body>
      </body>
      <body name="leg_4" pos="0.2 -0.2 0">
        <joint name="hip_4" axis="0 0 1" range="-40 40"/>
        <geom name="leg_geom_4" fromto="0 0 0 0.2 -0.2 0"/>
        <body name="foot_4" pos="0.2 -0.2 0">
          <joint name="ankle_4" axis="1 1 0" range="30 100"/>
          <geom name="foot_geom_4" fromto="0 0 0 0.4 -0.4 0"/>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <motor name="hip_1" joint="hip_1"/>
    <motor name="ankle_1" joint="ankle_1"/>
    <motor name="hip_2" joint="hip_2"/>
    <motor name="ankle_2" joint="ankle_2"/>
    <motor name="hip_3" joint="hip_3"/>
    <motor name="ankle_3" joint="ankle_3"/>
    <motor name="hip_4" joint="hip_4"/>
    <motor name="ankle_4" joint="ankle_4"/>
  </actuator>
</mujoco>
