<!-- cell.xml - the paper's cell (Zielinski, sec. 2, Fig. 1) for reactc's mujoco backend
     (docs/mujoco.md). The world frame is the conveyor frame of runtime/sim/README.md: X along
     the belt's motion, Y across it from the edge where barrier G2 starts (y = 0), Z up from
     the belt surface (z = 0). Channels, by name: receptors G1 G2 (IR barriers) and G3 G4
     (the jaws' proximity sensors), rangefinders thresholded by the numerics threshold:NAME;
     effectors conveyor (the belt's slide joint), robot.x .. robot.c (the robot's six axes,
     joints driven to the commanded pose) and gripper (the jaw opening, a position servo on
     the tendon between the two fingers). -->
<mujoco model="conveyor cell">
  <compiler angle="radian" boundmass="0.5" boundinertia="0.001"/>
  <!-- 1 ms: the controller's 2 ms period is 2 substeps. -->
  <option timestep="0.001" integrator="implicitfast" cone="elliptic" impratio="10" noslip_iterations="10">
    <flag multiccd="enable"/>
  </option>

  <custom>
    <!-- A bool receptor bound to a rangefinder reads true when 0 <= distance < threshold. -->
    <numeric name="threshold:G1" data="0.34"/>   <!-- emitter 2 cm off the edge, belt 0.3 m wide -->
    <numeric name="threshold:G2" data="0.45"/>   <!-- the diagonal beam across the belt -->
    <numeric name="threshold:G3" data="0.005"/>  <!-- 5 mm ahead of the rear finger tip -->
    <numeric name="threshold:G4" data="0.005"/>  <!-- 5 mm ahead of the front finger tip -->
    <!-- The sim's scenario keys (runtime/sim/README.md) this cell fixes: a scenario may give
         them only with these values (cylinder.diameter and .height it may change). -->
    <numeric name="scenario:barrier.x_g1" data="0.2"/>
    <numeric name="scenario:barrier.l" data="0.1"/>
    <numeric name="scenario:barrier.theta" data="0.7853981633974483"/>
    <numeric name="scenario:gripper.finger_length" data="0.05"/>
    <numeric name="scenario:gripper.sensor_range" data="0.005"/>
    <numeric name="scenario:cylinder.diameter" data="0.04"/>
    <numeric name="scenario:cylinder.height" data="0.06"/>
    <!-- Outcomes (docs/mujoco.md): an impact is a finger pressing on the cylinder with more
         than 1 N before the jaws are commanded closed (opening <= d + 2 mm); the grasp
         succeeds when the cylinder's center ends above 55 mm (lifted by 25 mm or more). -->
    <text name="outcome.impact" data="finger_rear finger_front with cylinder above 1 until gripper &lt;= 0.042"/>
    <text name="outcome.success" data="cylinder.z &gt; 0.055"/>
  </custom>

  <default>
    <geom friction="1 0.02 0.0001" solref="0.004 1"/>
  </default>

  <worldbody>
    <!-- The belt: a slab 3 m long, 0.3 m wide, its top face at z = 0, on a slide joint along
         X that the backend drives to the commanded position (the conveyor effector). -->
    <body name="belt" pos="0 0 0">
      <joint name="conveyor" type="slide" axis="1 0 0" armature="1000"/>
      <geom name="belt" type="box" size="1.5 0.15 0.01" pos="0.5 0.15 -0.01" mass="50"
            rgba="0.25 0.25 0.25 1"/>
    </body>

    <!-- The cylinder: 40 mm across, 60 mm tall, 100 g, standing on the belt. -->
    <body name="cylinder" pos="0.15 0.06 0.03">
      <freejoint name="cylinder"/>
      <geom name="cylinder" type="cylinder" size="0.02 0.03" mass="0.1" rgba="0.8 0.3 0.2 1"/>
    </body>

    <!-- IR barriers 5 mm above the belt. G1 is the beam x = x_G1 = 0.2 across the belt; G2
         crosses the belt edge at x_G1 + l = 0.3 at theta = pi/4 to +X. Each emitter stands
         2 cm off the edge (y = -0.02) and looks along its site's +Z. -->
    <site name="G1" pos="0.2 -0.02 0.005" zaxis="0 1 0" size="0.003" rgba="1 0 0 1"/>
    <site name="G2" pos="0.28 -0.02 0.005" zaxis="0.7071067811865476 0.7071067811865476 0"
          size="0.003" rgba="1 0 0 1"/>

    <!-- The robot: six axes in the conveyor frame (X Y Z, then Z-Y-X Euler angles a b c
         about the finger tips), each joint's position equal to its commanded coordinate
         (ref = its initial value). The tips start at (0.3, -0.05, 0.1), off the belt. The
         backend drives these joints to the commands; their armature makes them the stiff
         axes of a position-controlled robot, which a held cylinder's weight does not move. -->
    <body name="robot_x" pos="0.3 0 0">
      <joint name="robot.x" type="slide" axis="1 0 0" ref="0.3" armature="1000"/>
      <body name="robot_y" pos="0 -0.05 0">
        <joint name="robot.y" type="slide" axis="0 1 0" ref="-0.05" armature="1000"/>
        <body name="robot_z" pos="0 0 0.1">
          <joint name="robot.z" type="slide" axis="0 0 1" ref="0.1" armature="1000"/>
          <body name="robot_a">
            <joint name="robot.a" type="hinge" axis="0 0 1" armature="1000"/>
            <body name="robot_b">
              <joint name="robot.b" type="hinge" axis="0 1 0" armature="1000"/>
              <body name="gripper">
                <joint name="robot.c" type="hinge" axis="1 0 0" armature="1000"/>
                <geom name="palm" type="box" size="0.045 0.005 0.005" pos="0 -0.05 0.045"
                      mass="0.5" rgba="0.5 0.5 0.6 1"/>
                <!-- Two fingers, bars along Y reaching back 50 mm from their tips (the body
                     origin's y), 40 mm tall from the tip height up, 2 mm thick; each on a
                     slide along X whose position is its x (rear at -opening/2). G3 and G4
                     sit on the tips' inner sides, 0.5 mm inside the jaw, looking along +Y:
                     what they see ahead the finger's face would hit. -->
                <body name="finger_rear" pos="-0.03 0 0">
                  <joint name="jaw_rear" type="slide" axis="1 0 0" ref="-0.03" damping="5"/>
                  <geom name="finger_rear" type="box" condim="4" size="0.001 0.025 0.02" pos="0 -0.025 0.02"
                        mass="0.2" rgba="0.7 0.7 0.7 1"/>
                  <site name="G3" pos="0.0015 0 0.005" zaxis="0 1 0" size="0.002"/>
                </body>
                <body name="finger_front" pos="0.03 0 0">
                  <joint name="jaw_front" type="slide" axis="1 0 0" ref="0.03" damping="5"/>
                  <geom name="finger_front" type="box" condim="4" size="0.001 0.025 0.02" pos="0 -0.025 0.02"
                        mass="0.2" rgba="0.7 0.7 0.7 1"/>
                  <site name="G4" pos="-0.0015 0 0.005" zaxis="0 1 0" size="0.002"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <tendon>
    <!-- The jaw opening: front finger's x minus the rear one's. -->
    <fixed name="opening">
      <joint joint="jaw_front" coef="1"/>
      <joint joint="jaw_rear" coef="-1"/>
    </fixed>
  </tendon>

  <equality>
    <!-- The jaws open and close symmetrically about the tip center. -->
    <joint joint1="jaw_rear" joint2="jaw_front" polycoef="0 -1 0 0 0"/>
  </equality>

  <actuator>
    <!-- The jaw opening follows the gripper command (m); it squeezes what it closes on. -->
    <position name="gripper" tendon="opening" kp="10000" kv="100" ctrlrange="0 0.1"
              ctrllimited="true"/>
  </actuator>

  <sensor>
    <rangefinder name="G1" site="G1"/>
    <rangefinder name="G2" site="G2"/>
    <rangefinder name="G3" site="G3"/>
    <rangefinder name="G4" site="G4"/>
  </sensor>
</mujoco>
