<!--
WAM FlipUp ([GB12] Sect. 4.1, [GB11] Sect. IV-A): a square foam block lies at the edge of a bench, its
near end protruding towards the robot. The hand comes from below: it starts 0.14 m under the
block and meets the protruding end on its way up, lifting it with wam/shoulder_pitch_joint
(lff_sim_bridge/tasks/flipup.py documents the task).

Numbers (the start pose is the task's: shoulder_pitch 1.66, elbow_pitch -0.2, wrist_yaw 0,
wrist_pitch 0.27, so the forearm points 6 deg up and the palm faces the bench, its axis 9 deg
below level; the upper arm then clears the shoulder column by 7 mm, which it touches beyond
1.72 rad):
  - the palm (a disc of radius 0.04, 16 mm thick) is 0.142 m below the block at the start; its
    rim's top meets the block's underside at shoulder_pitch 1.50, 35 % of the way to 1.2, with
    the palm's axis level (palm centre x 0.884, z 0.464), 6-22 mm inside the near end;
  - bench front edge x = 0.912, top z = 0.504: the palm passes the bench's face 6.5 mm clear,
    the wrist ball 35 mm (the hand's farthest reach, at shoulder_pitch 1.64); past the contact
    the hand moves up and back, away from the block;
  - block 0.12 x 0.058 x 0.058 m, 12 g (polyurethane foam, about 30 kg/m^3); its near end at
    x 0.870 protrudes 42 mm over the edge and its centre of mass is 18 mm inside it, so the
    block falling back stays on the bench. It pivots about its far bottom edge, its balance
    point 64.2 deg from lying; the palm slides off its near end after lifting it 18-30 deg.
Friction: foam on the bench 1.6 (the block pivots about its far edge without sliding); the
hand's smooth shell against foam 0.3 (explicit pairs), so the rising palm slides along the
block's underside instead of dragging it towards the robot.
-->
<mujoco model="flipup">
  <include file="wam.xml"/>

  <worldbody>
    <!-- Half transparent, so that renderings from the front show the hand under the block. -->
    <geom name="bench" type="box" pos="1.112 0 0.252" size="0.2 0.15 0.252"
          rgba="0.6 0.45 0.3 0.35"/>
    <body name="block" pos="0.93 0 0.533">
      <freejoint name="block"/>
      <geom name="block" type="box" size="0.06 0.029 0.029" mass="0.012"
            friction="1.6 0.01 0.001" rgba="0.95 0.55 0.1 1"/>
    </body>
  </worldbody>

  <contact>
    <pair geom1="block" geom2="wam/wrist_pitch_ball" friction="0.3 0.3 0.01 0.001 0.001"/>
    <pair geom1="block" geom2="wam/wrist_yaw_housing" friction="0.3 0.3 0.01 0.001 0.001"/>
    <pair geom1="block" geom2="wam/palm" friction="0.3 0.3 0.01 0.001 0.001"/>
    <pair geom1="block" geom2="wam/forearm" friction="0.3 0.3 0.01 0.001 0.001"/>
  </contact>
</mujoco>
