<!--
  roska's cabinet for the franka_cabinet task: a 0.6 m wide, 0.4 m deep, 0.8 m tall cabinet of
  primitive geoms with two drawers above two doors, like the "sektion" cabinet of IsaacGymEnvs'
  FrankaCabinet (written for roska, our own model). Frame: the cabinet stands on the floor at the
  origin, its front (and the drawer handles) faces +x.

  Joints in IsaacGym's cabinet DOF order: door_left_joint, door_right_joint (hinges),
  drawer_bottom_joint, drawer_top_joint (slides along +x, 0.4 m travel). The task opens the top
  drawer (cabinet_dof_pos[:, 3]); the site drawer_top:grasp marks the middle of its handle.
  Loaded on its own it is a valid model; roska attaches it next to gymnasium-robotics' Franka.
-->
<mujoco model="roska_cabinet">
  <compiler angle="radian" autolimits="true"/>

  <asset>
    <material name="cabinet:wood" rgba="0.78 0.74 0.66 1"/>
    <material name="cabinet:front" rgba="0.86 0.83 0.76 1"/>
    <material name="cabinet:inner" rgba="0.6 0.56 0.5 1"/>
    <material name="cabinet:handle" rgba="0.25 0.25 0.27 1" specular="0.6" shininess="0.6"/>
  </asset>

  <default>
    <default class="cabinet">
      <geom type="box" material="cabinet:wood" friction="0.8 0.005 0.0001" contype="1" conaffinity="1"/>
      <joint damping="10" armature="0.005" frictionloss="0.1"/>
      <default class="cabinet:handle">
        <geom type="capsule" size="0.01" material="cabinet:handle" friction="1 0.005 0.0001"/>
      </default>
      <default class="cabinet:post">
        <geom type="cylinder" size="0.007 0.02" material="cabinet:handle"/>
      </default>
      <default class="cabinet:tray">
        <geom material="cabinet:inner" density="300"/>
      </default>
    </default>
  </default>

  <worldbody>
    <body name="cabinet" childclass="cabinet">
      <!-- carcass: sides, top, bottom, back, shelf between doors and drawers, drawer divider -->
      <geom name="cabinet:left" size="0.2 0.01 0.4" pos="0 0.29 0.4"/>
      <geom name="cabinet:right" size="0.2 0.01 0.4" pos="0 -0.29 0.4"/>
      <geom name="cabinet:top" size="0.2 0.3 0.01" pos="0 0 0.79"/>
      <geom name="cabinet:bottom" size="0.2 0.3 0.01" pos="0 0 0.01"/>
      <geom name="cabinet:back" size="0.01 0.28 0.38" pos="-0.19 0 0.4"/>
      <geom name="cabinet:shelf" size="0.19 0.28 0.01" pos="0 0 0.4"/>
      <geom name="cabinet:divider" size="0.19 0.28 0.005" pos="0 0 0.6"/>

      <body name="door_left" pos="0.2 0.28 0.205">
        <joint name="door_left_joint" type="hinge" axis="0 0 1" range="0 1.57"/>
        <geom name="door_left" size="0.01 0.139 0.185" pos="0.01 -0.139 0" material="cabinet:front"/>
        <geom class="cabinet:post" pos="0.04 -0.25 0.1" euler="0 1.5708 0"/>
        <geom class="cabinet:post" pos="0.04 -0.25 -0.1" euler="0 1.5708 0"/>
        <geom class="cabinet:handle" fromto="0.06 -0.25 -0.11 0.06 -0.25 0.11"/>
      </body>
      <body name="door_right" pos="0.2 -0.28 0.205">
        <joint name="door_right_joint" type="hinge" axis="0 0 -1" range="0 1.57"/>
        <geom name="door_right" size="0.01 0.139 0.185" pos="0.01 0.139 0" material="cabinet:front"/>
        <geom class="cabinet:post" pos="0.04 0.25 0.1" euler="0 1.5708 0"/>
        <geom class="cabinet:post" pos="0.04 0.25 -0.1" euler="0 1.5708 0"/>
        <geom class="cabinet:handle" fromto="0.06 0.25 -0.11 0.06 0.25 0.11"/>
      </body>

      <body name="drawer_bottom" pos="0 0 0.5">
        <joint name="drawer_bottom_joint" type="slide" axis="1 0 0" range="0 0.4"/>
        <geom name="drawer_bottom:front" size="0.01 0.278 0.088" pos="0.21 0 0" material="cabinet:front"/>
        <geom class="cabinet:tray" size="0.18 0.26 0.005" pos="0.02 0 -0.075"/>
        <geom class="cabinet:tray" size="0.18 0.005 0.05" pos="0.02 0.255 -0.03"/>
        <geom class="cabinet:tray" size="0.18 0.005 0.05" pos="0.02 -0.255 -0.03"/>
        <geom class="cabinet:tray" size="0.005 0.26 0.05" pos="-0.16 0 -0.03"/>
        <geom class="cabinet:post" pos="0.24 0.09 0" euler="0 1.5708 0"/>
        <geom class="cabinet:post" pos="0.24 -0.09 0" euler="0 1.5708 0"/>
        <geom class="cabinet:handle" fromto="0.26 -0.1 0 0.26 0.1 0"/>
      </body>

      <body name="drawer_top" pos="0 0 0.7">
        <joint name="drawer_top_joint" type="slide" axis="1 0 0" range="0 0.4"/>
        <geom name="drawer_top:front" size="0.01 0.278 0.083" pos="0.21 0 0" material="cabinet:front"/>
        <geom class="cabinet:tray" size="0.18 0.26 0.005" pos="0.02 0 -0.07"/>
        <geom class="cabinet:tray" size="0.18 0.005 0.05" pos="0.02 0.255 -0.025"/>
        <geom class="cabinet:tray" size="0.18 0.005 0.05" pos="0.02 -0.255 -0.025"/>
        <geom class="cabinet:tray" size="0.005 0.26 0.05" pos="-0.16 0 -0.025"/>
        <geom class="cabinet:post" pos="0.24 0.09 0" euler="0 1.5708 0"/>
        <geom class="cabinet:post" pos="0.24 -0.09 0" euler="0 1.5708 0"/>
        <geom name="drawer_top:handle" class="cabinet:handle" fromto="0.26 -0.1 0 0.26 0.1 0"/>
        <site name="drawer_top:grasp" pos="0.26 0 0" size="0.005" rgba="1 0 0 1" group="5"/>
      </body>
    </body>
  </worldbody>

  <contact>
    <!-- drawers and doors move on their joints: no contacts with the carcass or each other -->
    <exclude body1="cabinet" body2="door_left"/>
    <exclude body1="cabinet" body2="door_right"/>
    <exclude body1="cabinet" body2="drawer_bottom"/>
    <exclude body1="cabinet" body2="drawer_top"/>
    <exclude body1="door_left" body2="door_right"/>
    <exclude body1="drawer_bottom" body2="drawer_top"/>
    <exclude body1="door_left" body2="drawer_bottom"/>
    <exclude body1="door_right" body2="drawer_bottom"/>
  </contact>
</mujoco>
