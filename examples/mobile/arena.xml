<!-- arena.xml - a walled arena for reactc's mujoco backend (docs/mujoco.md) with a planar
     mobile base, three IR rangefinders and one obstacle between the start and the goal.
     World frame: X from the start toward the goal, Y to the robot's left, Z up from the
     floor. The arena's inside is x in [0, 2.4], y in [-0.8, 0.8]. Channels, by name:
     receptors ir_left ir_front ir_right (rangefinders, cutoff 1 m: they read -1 when the
     ray hits nothing within reach, the distance otherwise); effector base { x y a }, the
     three joints base.x base.y (slides) and base.a (the heading, a hinge about Z), which
     the backend drives to the commanded pose. The base is a unicycle: the controller
     integrates forward speed and turn rate into that pose. -->
<mujoco model="mobile arena">
  <compiler angle="radian" boundmass="0.5" boundinertia="0.001"/>
  <!-- 2 ms: the controller's 20 ms period is 10 substeps. -->
  <option timestep="0.002" gravity="0 0 0"/>

  <custom>
    <!-- Outcomes: any contact of the base with a wall or the obstacle pressing with more
         than 0.01 N is an impact; the goal is reached when the base ends beyond x = 1.9
         (the goal marker is at x = 2.0). -->
    <text name="outcome.impact"
          data="chassis with wall_n wall_s wall_e wall_w obstacle above 0.01"/>
    <text name="outcome.success" data="chassis.x &gt; 1.9"/>
    <!-- What the report calls the two ends of a halt ok (the cell's are grasped and missed). -->
    <text name="outcome.success_name" data="reached"/>
    <text name="outcome.failure_name" data="not_reached"/>
  </custom>

  <default>
    <geom friction="0.5 0.01 0.0001"/>
  </default>

  <worldbody>
    <geom name="floor" type="plane" size="1.4 1.0 0.01" pos="1.2 0 0" rgba="0.8 0.8 0.75 1"/>
    <!-- Four walls, 5 cm thick and 20 cm tall, their inner faces on the arena's edges. -->
    <geom name="wall_n" type="box" size="1.25 0.025 0.1" pos="1.2 0.825 0.1" rgba="0.4 0.4 0.5 1"/>
    <geom name="wall_s" type="box" size="1.25 0.025 0.1" pos="1.2 -0.825 0.1" rgba="0.4 0.4 0.5 1"/>
    <geom name="wall_w" type="box" size="0.025 0.8 0.1" pos="-0.025 0 0.1" rgba="0.4 0.4 0.5 1"/>
    <geom name="wall_e" type="box" size="0.025 0.8 0.1" pos="2.425 0 0.1" rgba="0.4 0.4 0.5 1"/>
    <!-- The obstacle: a block 20 cm deep and 50 cm wide across the straight line from the
         start to the goal. -->
    <geom name="obstacle" type="box" size="0.1 0.25 0.1" pos="1.2 0 0.1" rgba="0.6 0.3 0.2 1"/>
    <!-- The goal marker: a site (rangefinders do not see sites) at (2.0, 0). -->
    <site name="goal" type="cylinder" size="0.08 0.002" pos="2.0 0 0.002" rgba="0.1 0.8 0.1 1"/>

    <!-- The base starts at (0.3, 0) facing +X. Each joint's position is its coordinate
         (0 at the start, so the pose is measured from the start, (0.3, 0) in the world); the large armature keeps contact forces from pushing
         the driven axes between substeps. -->
    <body name="base_x" pos="0.3 0 0">
      <joint name="base.x" type="slide" axis="1 0 0" armature="1000"/>
      <body name="base_y">
        <joint name="base.y" type="slide" axis="0 1 0" armature="1000"/>
        <body name="chassis" pos="0 0 0.05">
          <joint name="base.a" type="hinge" axis="0 0 1" armature="1000"/>
          <!-- A disc 10 cm in radius, 8 cm tall, clear of the floor by 1 cm. -->
          <geom name="chassis" type="cylinder" size="0.1 0.04" mass="2" rgba="0.2 0.4 0.8 1"/>
          <!-- Two wheels (visual only: the joints above move the base). -->
          <geom name="wheel_l" type="cylinder" size="0.035 0.01" pos="0 0.08 -0.015"
                euler="1.5707963 0 0" contype="0" conaffinity="0" mass="0.1" rgba="0.1 0.1 0.1 1"/>
          <geom name="wheel_r" type="cylinder" size="0.035 0.01" pos="0 -0.08 -0.015"
                euler="1.5707963 0 0" contype="0" conaffinity="0" mass="0.1" rgba="0.1 0.1 0.1 1"/>
          <!-- IR rangefinders on the rim, 4 cm above the floor, looking along their site's
               +Z: front along the heading, left and right at 45 degrees to it. -->
          <site name="ir_front" pos="0.1 0 0" zaxis="1 0 0" size="0.005" rgba="1 0 0 1"/>
          <site name="ir_left" pos="0.0707 0.0707 0" zaxis="0.7071 0.7071 0" size="0.005" rgba="1 0 0 1"/>
          <site name="ir_right" pos="0.0707 -0.0707 0" zaxis="0.7071 -0.7071 0" size="0.005" rgba="1 0 0 1"/>
        </body>
      </body>
    </body>
  </worldbody>

  <sensor>
    <rangefinder name="ir_left" site="ir_left" cutoff="1"/>
    <rangefinder name="ir_front" site="ir_front" cutoff="1"/>
    <rangefinder name="ir_right" site="ir_right" cutoff="1"/>
  </sensor>
</mujoco>
