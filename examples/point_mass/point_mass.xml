<!-- A point mass on a table: two slide joints (x, y), a motor on each, a target site. -->
<mujoco model="point_mass">
  <compiler autolimits="true"/>
  <option timestep="0.01"/>
  <worldbody>
    <light pos="0 0 3" dir="0 0 -1"/>
    <geom name="table" type="plane" size="1.2 1.2 0.1" rgba="0.8 0.8 0.8 1"/>
    <site name="target" type="sphere" pos="0.5 0.3 0.05" size="0.06" rgba="1 0.2 0.2 0.5"/>
    <body name="mass" pos="0 0 0.05">
      <joint name="slide_x" type="slide" axis="1 0 0" range="-1 1" damping="1"/>
      <joint name="slide_y" type="slide" axis="0 1 0" range="-1 1" damping="1"/>
      <geom name="mass" type="sphere" size="0.05" mass="0.5" contype="0" conaffinity="0"
            rgba="0.2 0.4 1 1"/>
    </body>
  </worldbody>
  <actuator>
    <motor name="motor_x" joint="slide_x" gear="2" ctrlrange="-1 1"/>
    <motor name="motor_y" joint="slide_y" gear="2" ctrlrange="-1 1"/>
  </actuator>
</mujoco>
