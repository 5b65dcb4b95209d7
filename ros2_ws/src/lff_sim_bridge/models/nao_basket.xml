<!--
NAO basket throw ([MRM13] Sect. VI): a ball in NAO's right hand, a basket on the floor 0.40 m in
front of the robot; lff_sim_bridge/tasks/nao_basket.py documents the task.

The start pose is the task's: right arm straight (RShoulderRoll 0, RElbowYaw 0, RElbowRoll at
its 0.04 rad stop, RWristYaw 0), raised up and back to RShoulderPitch -2.0, so the arm throws
in the plane y = -0.113 (the shoulder is at y -0.098, the elbow offsets another 15 mm).

  - the ball: 50 mm, 20 g (a foam ball), held in the hand by the weld "grip" 30 mm beyond the
    hand's frame (body r_gripper), which the task releases at a fixed RShoulderPitch. The ball
    does not collide with the robot (contype 2), so a released ball flies clear of the arm that
    swings on under it;
  - the basket: open at the top, inside 0.08 x 0.08 m and 0.06 m high, centred 0.40 m in front
    of the torso on the throwing arm's line.
-->
<mujoco model="nao_basket">
  <include file="nao.xml"/>

  <default>
    <default class="basket">
      <geom type="box" contype="2" conaffinity="2" rgba="0.85 0.5 0.15 1"/>
    </default>
  </default>

  <worldbody>
    <body name="ball" pos="-0.06 -0.11 0.68">
      <freejoint name="ball"/>
      <geom name="ball" type="sphere" size="0.025" mass="0.02" contype="2" conaffinity="2"
            rgba="0.9 0.15 0.15 1"/>
    </body>

    <geom name="basket_bottom" class="basket" pos="0.40 -0.113 0.003" size="0.048 0.048 0.003"/>
    <geom name="basket_near" class="basket" pos="0.356 -0.113 0.03" size="0.004 0.048 0.03"/>
    <geom name="basket_far" class="basket" pos="0.444 -0.113 0.03" size="0.004 0.048 0.03"/>
    <geom name="basket_left" class="basket" pos="0.40 -0.069 0.03" size="0.048 0.004 0.03"/>
    <geom name="basket_right" class="basket" pos="0.40 -0.157 0.03" size="0.048 0.004 0.03"/>
  </worldbody>

  <equality>
    <weld name="grip" body1="r_gripper" body2="ball" relpose="0.03 0 0 1 0 0 0" solref="0.004 1"/>
  </equality>

  <contact>
    <pair geom1="ball" geom2="floor"/>
  </contact>
</mujoco>
