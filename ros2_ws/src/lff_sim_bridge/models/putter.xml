<!--
A putter on two driven joints, the striker of the mini-golf task ([GB12] Sect. 7 used "a
simulated robot arm"; the study needs only a strike of a given speed and direction, so this
project uses a putter swung by a motor, as a putting robot does). Written for this project.

What the file holds (lff_sim_bridge/README.md, "Model files"):
  - putter/aim_joint: a hinge about the vertical axis through the ball's centre (the base
    body's origin is where the ball lies): it turns the putter around the ball to aim;
  - putter/swing_joint: a hinge about a horizontal axis 0.822 m above the ground, across the
    aim; positive swings the head forward (along the aim). At 0 the pendulum hangs straight
    down and the head's face is 1.5 mm behind a ball lying at the base's origin; the head's
    centre rides 21.35 mm above the ground, a golf ball's radius, so its face meets the ball
    at its equator;
  - one <velocity> servo per joint, named like it, `ctrlrange` = velocity limit [rad/s],
    `kv` about 100 /s times the joint's inertia; `armature` a plausible motor inertia;
  - keyframe "home": aimed straight (+x), hanging;
  - gravcomp="1" on both moving bodies, actuatorgravcomp="true" on both joints.
Masses: a 350 g head (a heavy putter head), a 100 g shaft, a 500 g aiming hub. The stand is
drawn but collides with nothing; the shaft and hub neither. The head collides with the ball
only (contype/conaffinity 2; the ball of the golf scene has both bits, the green only bit 1),
so a head swinging over a bump of the green never digs into it.
-->
<mujoco model="putter">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.002" integrator="implicitfast"/>

  <default>
    <joint type="hinge" damping="0.01" actuatorgravcomp="true"/>
    <geom rgba="0.82 0.82 0.85 1" condim="3" contype="0" conaffinity="0"/>
  </default>

  <asset>
    <texture name="sky" type="skybox" builtin="gradient" rgb1="0.88 0.92 0.96"
             rgb2="0.5 0.56 0.62" width="64" height="64"/>
  </asset>

  <worldbody>
    <light name="key" pos="1.5 -1.5 3" dir="-0.5 0.5 -1" directional="true"/>
    <geom name="floor" type="plane" size="6 6 0.05" rgba="0.55 0.6 0.65 1" contype="1"
          conaffinity="1"/>

    <body name="putter/base_link" pos="0 0 0">
      <geom name="putter/stand" type="capsule" fromto="0 0.3 0 0 0.3 0.86" size="0.015"
            rgba="0.25 0.25 0.28 1" mass="2"/>
      <geom name="putter/boom" type="capsule" fromto="0 0.3 0.86 0 0 0.86" size="0.012"
            rgba="0.25 0.25 0.28 1" mass="0.5"/>

      <body name="putter/aim_link" pos="0 0 0.82135" gravcomp="1">
        <joint name="putter/aim_joint" axis="0 0 1" range="-1.2 1.2" actuatorfrcrange="-10 10"
               armature="0.05"/>
        <geom name="putter/hub" type="cylinder" size="0.03 0.02" pos="0 0 0.02" mass="0.5"
              rgba="0.25 0.25 0.28 1"/>
        <geom name="putter/hanger" type="capsule" fromto="0 0 0 -0.035 0 0" size="0.008"
              mass="0.05"/>

        <body name="putter/swing_link" pos="-0.03485 0 0" gravcomp="1">
          <joint name="putter/swing_joint" axis="0 -1 0" range="-0.9 0.9"
                 actuatorfrcrange="-20 20" armature="0.05"/>
          <geom name="putter/shaft" type="capsule" fromto="0 0 0 0 0 -0.78" size="0.006"
                mass="0.1"/>
          <geom name="putter/head" type="box" pos="0 0 -0.8" size="0.012 0.05 0.012"
                mass="0.35" rgba="0.3 0.3 0.35 1" contype="2" conaffinity="2"/>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <velocity name="putter/aim_joint" joint="putter/aim_joint" kv="6" ctrlrange="-1.0 1.0"
              forcerange="-10 10"/>
    <velocity name="putter/swing_joint" joint="putter/swing_joint" kv="30" ctrlrange="-5.0 5.0"
              forcerange="-20 20"/>
  </actuator>

  <keyframe>
    <key name="home" qpos="0 0"/>
  </keyframe>
</mujoco>
