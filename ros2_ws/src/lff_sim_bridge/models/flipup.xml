<!--
WAM FlipUp (000 Sect. 4.1, 001 Sect. IV-A): a square foam block lies at the edge of a low
bench, its near end protruding towards the robot. The hand comes from below, touching the
protruding end, and lifts it with wam/shoulder_pitch_joint (lff_sim_bridge/tasks/flipup.py
documents the task).

Numbers (the start pose is the task's: shoulder_pitch 1.75, elbow_pitch -0.2, wrist_yaw
-1.5708, wrist_pitch 1.57, so the forearm points 12 deg up and the palm sideways, out of the
way; the wrist centre is then at x 0.8322, z 0.2549):
  - bench top z = 0.296: the top of the wrist ball (radius 0.04) 1 mm below the block;
  - bench front edge x = 0.878: 6 mm in front of the wrist ball, which only moves back and up
    from there;
  - block 0.18 x 0.075 x 0.075 m, 36 g (polyurethane foam, about 36 kg/m^3); its near end at
    x 0.822 protrudes 56 mm over the edge and its centre of mass is 34 mm inside it, so the
    block falling back stays on the bench. The wrist ball touches the block 10 mm from its
    near end: lifted, the block slides off the hand after about 45 deg, short of its balance
    point (67.4 deg from lying), so it can only stand up after a flight.
Friction: foam on the bench 1.6 (the block pivots about its far edge without sliding); the
hand's smooth shell against foam 0.3 (explicit pairs), so the rising hand slides under the
block instead of dragging it towards the robot.
-->
<mujoco model="flipup">
  <include file="wam.xml"/>

  <worldbody>
    <geom name="bench" type="box" pos="1.078 0 0.148" size="0.2 0.15 0.148"
          rgba="0.6 0.45 0.3 1"/>
    <body name="block" pos="0.912 0 0.3335">
      <freejoint name="block"/>
      <geom name="block" type="box" size="0.09 0.0375 0.0375" mass="0.036"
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
