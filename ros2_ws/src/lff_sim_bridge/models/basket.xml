<!--
WAM Basket ([GB12] Sect. 4.1, [GB11] Sect. IV-B): a catapult on a stand beside the arm launches a
ball at a basket on the wall opposite; lff_sim_bridge/tasks/basket.py documents the task.

The start pose is the task's: shoulder_pitch 0.6, elbow_pitch 1.2, wrist_yaw -1.5708,
wrist_pitch 1.57; the wrist centre is then at x 0.6501, z 0.7502 and the palm, a disc of radius
0.04 facing -y at y = -0.055, rests with its rim 1 mm above the catapult's pad.

The catapult (body "lever", a hinge about y at x 0.5635, z 0.6665, rising positive):
  - the pad, a plate at y -0.105 .. -0.045 reaching 0.118 m from the pivot, set 20 deg up on the
    lever, which the palm presses 0.11 m from the pivot. Tilted so, it meets the palm, which
    moves down and forward, nearly square on: the lever turns 6.8 times as fast as the shoulder
    at the start and still 5 times at 32 deg (a level pad there: 5.7, and 2.4 at 35 deg, so the
    lever would run ahead of the palm early). The palm's contact reaches the pad's end at
    38 deg; following through, the palm passes the pad's end 1-4 mm clear;
  - the arm's forearm and wrist ball (|y| < 0.04) pass beside the pad;
  - a counterweight under the pad balances the empty lever, so it coasts at the speed the hand
    gave it;
  - the throwing arm at y = -0.14, 0.35 m towards the robot, with a frictionless cup holding the
    ball; at rest it lies level on a rest post on the stand;
  - a stop bar catches the arm at 55 deg: the ball flies on, forward and 35 deg up, over the
    pivot.
The palm's push is the equality "push" (see there), the palm-pad contact stays for the rest.
The wall stands at x 0.95 (past anything the hand reaches); the basket, open at the top and
0.10 m deep, hangs on it in the catapult's plane with its lip (front rim) at z 0.85. The ball is
a 40 mm, 25 g rubber ball: it bounces a little off the wall, is damped in the basket.
-->
<mujoco model="basket">
  <include file="wam.xml"/>

  <default>
    <default class="catapult">
      <geom rgba="0.2 0.45 0.75 1"/>
    </default>
    <default class="fixture">
      <geom rgba="0.35 0.35 0.38 1"/>
    </default>
    <default class="basket">
      <geom type="box" rgba="0.85 0.5 0.15 1"/>
    </default>
  </default>

  <worldbody>
    <geom name="stand" class="fixture" type="box" pos="0.3585 -0.14 0.30325"
          size="0.185 0.06 0.30325" rgba="0.6 0.45 0.3 1"/>
    <geom name="bearing" class="fixture" type="box" pos="0.5535 -0.14 0.6365" size="0.01 0.015 0.03"
          contype="0" conaffinity="0"/>
    <geom name="rest" class="fixture" type="box" pos="0.2535 -0.14 0.6325" size="0.01 0.02 0.026"/>
    <!-- Touches the throwing arm's top face when the arm is 55 deg up (0.12 m from the pivot). -->
    <geom name="stop" class="fixture" type="capsule" size="0.008"
          fromto="0.5078 -0.17 0.774 0.5078 -0.11 0.774"/>
    <geom name="stop_post" class="fixture" type="cylinder" size="0.005"
          fromto="0.5078 -0.17 0.6065 0.5078 -0.17 0.774" contype="0" conaffinity="0"/>

    <body name="lever" pos="0.5635 0 0.6665">
      <joint name="lever" type="hinge" axis="0 1 0" damping="0.0005"/>
      <geom name="shaft" class="catapult" type="cylinder" size="0.006" fromto="0 -0.16 0 0 -0.045 0"
            mass="0.01"/>
      <!-- From 0.01 behind the pivot to 0.118 in front of it, 20 deg up. -->
      <geom name="pad" class="catapult" type="box" pos="0.0507 -0.075 0.0185"
            size="0.064 0.03 0.008" euler="0 -0.3491 0" mass="0.02"/>
      <geom name="counterweight" class="catapult" type="cylinder" size="0.015"
            fromto="0.0261 -0.118 -0.024 0.0261 -0.082 -0.024" mass="0.35" rgba="0.3 0.3 0.32 1"/>
      <geom name="arm" class="catapult" type="box" pos="-0.175 -0.14 0" size="0.175 0.015 0.008"
            mass="0.04"/>
      <geom name="cup" class="catapult" type="box" pos="-0.35 -0.14 0.012" size="0.03 0.025 0.004"
            mass="0.005"/>
      <geom name="cup_outer" class="catapult" type="box" pos="-0.384 -0.14 0.028"
            size="0.004 0.025 0.02" mass="0.002"/>
      <geom name="cup_inner" class="catapult" type="box" pos="-0.316 -0.14 0.028"
            size="0.004 0.025 0.02" mass="0.002"/>
    </body>

    <body name="ball" pos="0.2135 -0.14 0.7025">
      <freejoint name="ball"/>
      <geom name="ball" type="sphere" size="0.02" mass="0.025" rgba="0.9 0.15 0.15 1"/>
    </body>

    <!-- Half transparent, so that renderings from the front show the scene behind it. -->
    <geom name="wall" type="box" pos="1.0 -0.14 0.75" size="0.05 0.35 0.75" rgba="0.86 0.86 0.82 0.25"/>
    <geom name="basket_bottom" class="basket" pos="0.9 -0.14 0.774" size="0.05 0.07 0.004"/>
    <geom name="basket_front" class="basket" pos="0.854 -0.14 0.812" size="0.004 0.07 0.038"/>
    <geom name="basket_left" class="basket" pos="0.9 -0.066 0.812" size="0.05 0.004 0.038"/>
    <geom name="basket_right" class="basket" pos="0.9 -0.214 0.812" size="0.05 0.004 0.038"/>
  </worldbody>

  <equality>
    <!-- The palm pressing the pad, as a rigid contact without bounce: lever = f(shoulder pitch),
         a quartic the task fits to the palm-on-pad geometry at reset (polycoef is set there) and
         switches off where the palm stops pushing. -->
    <joint name="push" joint1="lever" joint2="wam/shoulder_pitch_joint" polycoef="0 0 0 0 0"
           solref="0.004 1" active="false"/>
  </equality>

  <contact>
    <pair geom1="pad" geom2="wam/palm" friction="0.3 0.3 0.01 0.001 0.001"/>
    <pair geom1="ball" geom2="cup" condim="1"/>
    <pair geom1="ball" geom2="cup_outer" condim="1"/>
    <pair geom1="ball" geom2="cup_inner" condim="1"/>
    <!-- Rolling friction: a ball that falls back onto the level arm comes to rest there. -->
    <pair geom1="ball" geom2="arm" condim="6" friction="0.8 0.8 0.01 0.002 0.002"/>
    <pair geom1="ball" geom2="wall" solref="0.01 0.3"/>
  </contact>
</mujoco>
