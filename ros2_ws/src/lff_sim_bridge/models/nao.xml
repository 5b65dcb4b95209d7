<!--
SoftBank/Aldebaran NAO H25 V4, written for this project from the published kinematics in
docs/robots.md (ros-naoqi nao_robot nao_description, naoV40 URDF). 26 joints as the real
robot reports them; RHipYawPitch is driven by the LHipYawPitch motor on the real robot, so here it
follows LHipYawPitch through a joint equality and has no servo of its own: 25 DOF, 25 servos.

The torso is fixed to the world with the soles 30 mm above the floor in the home pose, so leg
motions do not scuff the floor: the project's NAO experiments (a basket throw) need the arms,
not balance, and a free-floating humanoid would need a balance controller. Joint order is
naoqi's: head, left leg, right leg, left arm, right arm.

What the file holds (lff_sim_bridge/README.md, "Model files"):
  - joints named like naoqi's (HeadYaw ...), `range` = joint limits [rad] (LHand/RHand: the
    opening fraction 0..1, modelled as a finger hinge about x), `actuatorfrcrange` = effort
    limits [N m] (it bounds servo plus gravity compensation);
  - one <velocity> servo per actuated joint, named like its joint: `ctrlrange` = velocity limit
    [rad/s], `forcerange` = effort limit [N m], `kv` = velocity gain [N m s/rad], about
    100 /s times the joint's inertia at home (a velocity time constant of about 10 ms);
  - `damping`: a little joint friction, which passive teach joints feel (small against every
    servo's gain, so a servo still reaches its velocity limit);
  - keyframe "home": arms down at the sides, knees slightly bent, free of contacts;
  - every moving body has gravcomp="1" and every joint actuatorgravcomp="true".
Link masses are the URDF's; the wrist link's 0.1853 kg is split between the wrist (0.1653) and
the finger body of LHand/RHand (0.02), which needs a mass of its own. The geoms are primitives
sized like the real shells, each link's inertia is that of its main geom with the link's mass
(plausible, not published). `armature` stands for the reflected rotor inertia of the geared
motors (a plausible guess). The right side mirrors the left (y and the roll limits negated).
-->
<mujoco model="nao">
  <compiler angle="radian" eulerseq="XYZ" autolimits="true"/>
  <option timestep="0.002" integrator="implicitfast"/>

  <default>
    <joint type="hinge" damping="0.001" armature="0.002" actuatorgravcomp="true"/>
    <geom rgba="0.92 0.92 0.9 1" condim="3" friction="0.8 0.01 0.001"/>
    <default class="shell">
      <geom rgba="0.35 0.35 0.4 1" density="0"/>
    </default>
    <default class="head">
      <joint actuatorfrcrange="-1.547 1.547"/>
    </default>
    <default class="leg_roll">
      <joint axis="1 0 0" actuatorfrcrange="-3.348 3.348"/>
    </default>
    <default class="leg_pitch">
      <joint axis="0 1 0" actuatorfrcrange="-3.023 3.023"/>
    </default>
    <default class="hip_yaw_pitch">
      <joint actuatorfrcrange="-3.348 3.348" range="-1.14529 0.740718"/>
    </default>
    <default class="arm">
      <joint armature="0.001"/>
    </default>
  </default>

  <asset>
    <texture name="sky" type="skybox" builtin="gradient" rgb1="0.88 0.92 0.96"
             rgb2="0.5 0.56 0.62" width="64" height="64"/>
  </asset>

  <worldbody>
    <light name="key" pos="1 -1 2" dir="-0.5 0.5 -1" directional="true"/>
    <geom name="floor" type="plane" size="2 2 0.05" rgba="0.55 0.6 0.65 1"/>

    <body name="torso" pos="0 0 0.3507">
      <geom name="torso" type="box" size="0.04 0.05 0.075" pos="-0.005 0 0.03" mass="1.0496"/>

      <body name="Neck" pos="0 0 0.1265" gravcomp="1">
        <joint name="HeadYaw" class="head" axis="0 0 1" range="-2.08567 2.08567"/>
        <geom name="Neck" class="shell" type="cylinder" size="0.015 0.008" pos="0 0 0.008"
              mass="0.0644"/>
        <body name="Head" pos="0 0 0" gravcomp="1">
          <joint name="HeadPitch" class="head" axis="0 1 0" range="-0.671952 0.514872"
                 actuatorfrcrange="-1.532 1.532"/>
          <geom name="Head" type="sphere" size="0.06" pos="0 0 0.062" mass="0.6053"/>
          <geom name="eyes" class="shell" type="box" size="0.01 0.04 0.01" pos="0.052 0 0.07"/>
        </body>
      </body>

      <body name="LPelvis" pos="0 0.05 -0.085" gravcomp="1">
        <joint name="LHipYawPitch" class="hip_yaw_pitch" axis="0 0.7071 -0.7071"/>
        <geom name="LPelvis" class="shell" type="sphere" size="0.02" mass="0.0698"/>
        <body name="LHip" pos="0 0 0" gravcomp="1">
          <joint name="LHipRoll" class="leg_roll" range="-0.379435 0.79046"/>
          <geom name="LHip" class="shell" type="capsule" fromto="-0.015 0 0 0.015 0 0"
                size="0.022" mass="0.1305"/>
          <body name="LThigh" pos="0 0 0" gravcomp="1">
            <joint name="LHipPitch" class="leg_pitch" range="-1.53589 0.48398"/>
            <geom name="LThigh" type="capsule" fromto="0 0 -0.045 0 0 -0.075" size="0.028"
                  mass="0.3897"/>
            <body name="LTibia" pos="0 0 -0.1" gravcomp="1">
              <joint name="LKneePitch" class="leg_pitch" range="-0.0923279 2.11255"/>
              <geom name="LTibia" type="capsule" fromto="0 0 -0.015 0 0 -0.085" size="0.026"
                    mass="0.2914"/>
              <body name="LAnklePitch" pos="0 0 -0.1029" gravcomp="1">
                <joint name="LAnklePitch" class="leg_pitch" range="-1.18944 0.922581"/>
                <geom name="LAnklePitch" class="shell" type="sphere" size="0.018" mass="0.1342"/>
                <body name="l_ankle" pos="0 0 0" gravcomp="1">
                  <joint name="LAnkleRoll" class="leg_roll" range="-0.397761 0.768992"/>
                  <geom name="l_foot" type="box" size="0.075 0.04 0.01" pos="0.02 0 -0.03511"
                        mass="0.1618"/>
                  <site name="l_sole" pos="0 0 -0.04511" size="0.005"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>

      <body name="RPelvis" pos="0 -0.05 -0.085" gravcomp="1">
        <joint name="RHipYawPitch" class="hip_yaw_pitch" axis="0 0.7071 0.7071"/>
        <geom name="RPelvis" class="shell" type="sphere" size="0.02" mass="0.0698"/>
        <body name="RHip" pos="0 0 0" gravcomp="1">
          <joint name="RHipRoll" class="leg_roll" range="-0.79046 0.379435"/>
          <geom name="RHip" class="shell" type="capsule" fromto="-0.015 0 0 0.015 0 0"
                size="0.022" mass="0.1305"/>
          <body name="RThigh" pos="0 0 0" gravcomp="1">
            <joint name="RHipPitch" class="leg_pitch" range="-1.53589 0.48398"/>
            <geom name="RThigh" type="capsule" fromto="0 0 -0.045 0 0 -0.075" size="0.028"
                  mass="0.3897"/>
            <body name="RTibia" pos="0 0 -0.1" gravcomp="1">
              <joint name="RKneePitch" class="leg_pitch" range="-0.0923279 2.11255"/>
              <geom name="RTibia" type="capsule" fromto="0 0 -0.015 0 0 -0.085" size="0.026"
                    mass="0.2914"/>
              <body name="RAnklePitch" pos="0 0 -0.1029" gravcomp="1">
                <joint name="RAnklePitch" class="leg_pitch" range="-1.1863 0.932006"/>
                <geom name="RAnklePitch" class="shell" type="sphere" size="0.018" mass="0.1342"/>
                <body name="r_ankle" pos="0 0 0" gravcomp="1">
                  <joint name="RAnkleRoll" class="leg_roll" range="-0.768992 0.397761"/>
                  <geom name="r_foot" type="box" size="0.075 0.04 0.01" pos="0.02 0 -0.03511"
                        mass="0.1618"/>
                  <site name="r_sole" pos="0 0 -0.04511" size="0.005"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>

      <body name="LShoulder" pos="0 0.098 0.1" gravcomp="1">
        <joint name="LShoulderPitch" class="arm" axis="0 1 0" range="-2.08567 2.08567"
               actuatorfrcrange="-1.329 1.329"/>
        <geom name="LShoulder" class="shell" type="sphere" size="0.025" mass="0.075"/>
        <body name="LBicep" pos="0 0 0" gravcomp="1">
          <joint name="LShoulderRoll" class="arm" axis="0 0 1" range="-0.314159 1.32645"
                 actuatorfrcrange="-1.7835 1.7835"/>
          <geom name="LBicep" type="capsule" fromto="0.03 0 0 0.07 0 0" size="0.025"
                mass="0.1578"/>
          <body name="LElbow" pos="0.105 0.015 0" gravcomp="1">
            <joint name="LElbowYaw" class="arm" axis="1 0 0" range="-2.08567 2.08567"
                   actuatorfrcrange="-1.547 1.547"/>
            <geom name="LElbow" class="shell" type="cylinder" size="0.02 0.01" euler="0 1.5707963 0"
                  mass="0.0648"/>
            <body name="LForeArm" pos="0 0 0" gravcomp="1">
              <joint name="LElbowRoll" class="arm" axis="0 0 1" range="-1.54462 -0.0349066"
                     actuatorfrcrange="-1.532 1.532"/>
              <geom name="LForeArm" type="capsule" fromto="0.025 0 0 0.04 0 0" size="0.02"
                    mass="0.0776"/>
              <body name="l_wrist" pos="0.05595 0 0" gravcomp="1">
                <joint name="LWristYaw" class="arm" axis="1 0 0" range="-1.82387 1.82387"
                       actuatorfrcrange="-0.4075 0.4075"/>
                <geom name="l_wrist" type="capsule" fromto="0.0 0 0 0.03 0 0" size="0.02"
                      mass="0.1653"/>
                <body name="l_gripper" pos="0.05775 0 -0.0123" gravcomp="1">
                  <joint name="LHand" class="arm" axis="1 0 0" range="0 1"
                         actuatorfrcrange="-0.292 0.292"/>
                  <geom name="l_finger" class="shell" type="box" size="0.02 0.012 0.005"
                        pos="0.012 0 -0.008" mass="0.02"/>
                  <site name="l_gripper" pos="0.02 0 0" size="0.005"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>

      <body name="RShoulder" pos="0 -0.098 0.1" gravcomp="1">
        <joint name="RShoulderPitch" class="arm" axis="0 1 0" range="-2.08567 2.08567"
               actuatorfrcrange="-1.329 1.329"/>
        <geom name="RShoulder" class="shell" type="sphere" size="0.025" mass="0.075"/>
        <body name="RBicep" pos="0 0 0" gravcomp="1">
          <joint name="RShoulderRoll" class="arm" axis="0 0 1" range="-1.32645 0.314159"
                 actuatorfrcrange="-1.7835 1.7835"/>
          <geom name="RBicep" type="capsule" fromto="0.03 0 0 0.07 0 0" size="0.025"
                mass="0.1578"/>
          <body name="RElbow" pos="0.105 -0.015 0" gravcomp="1">
            <joint name="RElbowYaw" class="arm" axis="1 0 0" range="-2.08567 2.08567"
                   actuatorfrcrange="-1.547 1.547"/>
            <geom name="RElbow" class="shell" type="cylinder" size="0.02 0.01" euler="0 1.5707963 0"
                  mass="0.0648"/>
            <body name="RForeArm" pos="0 0 0" gravcomp="1">
              <joint name="RElbowRoll" class="arm" axis="0 0 1" range="0.0349066 1.54462"
                     actuatorfrcrange="-1.532 1.532"/>
              <geom name="RForeArm" type="capsule" fromto="0.025 0 0 0.04 0 0" size="0.02"
                    mass="0.0776"/>
              <body name="r_wrist" pos="0.05595 0 0" gravcomp="1">
                <joint name="RWristYaw" class="arm" axis="1 0 0" range="-1.82387 1.82387"
                       actuatorfrcrange="-0.4075 0.4075"/>
                <geom name="r_wrist" type="capsule" fromto="0.0 0 0 0.03 0 0" size="0.02"
                      mass="0.1653"/>
                <body name="r_gripper" pos="0.05775 0 -0.0123" gravcomp="1">
                  <joint name="RHand" class="arm" axis="1 0 0" range="0 1"
                         actuatorfrcrange="-0.292 0.292"/>
                  <geom name="r_finger" class="shell" type="box" size="0.02 0.012 0.005"
                        pos="0.012 0 -0.008" mass="0.02"/>
                  <site name="r_gripper" pos="0.02 0 0" size="0.005"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <contact>
    <!-- MuJoCo does not filter contacts between a body and a parent welded to the world. -->
    <exclude body1="torso" body2="Neck"/>
    <exclude body1="torso" body2="LPelvis"/>
    <exclude body1="torso" body2="RPelvis"/>
    <exclude body1="torso" body2="LShoulder"/>
    <exclude body1="torso" body2="RShoulder"/>
    <!-- Three joints meet in the hip and two in the ankle: the links on either side of those
         centres overlap by construction; the real shells keep them apart. -->
    <exclude body1="LPelvis" body2="LThigh"/>
    <exclude body1="RPelvis" body2="RThigh"/>
  </contact>

  <equality>
    <!-- RHipYawPitch = LHipYawPitch: one motor drives both on the real robot. The constraint is
         as stiff as a 2 ms timestep allows (time constant 2 timesteps): the two stay within
         about 1 mrad even under full-speed reversals. -->
    <joint name="RHipYawPitch_mimic" joint1="RHipYawPitch" joint2="LHipYawPitch"
           polycoef="0 1 0 0 0" solref="0.004 1"/>
  </equality>

  <actuator>
    <!-- LHipYawPitch's gain covers both hip links (RHipYawPitch follows it). -->
    <velocity name="HeadYaw" joint="HeadYaw" kv="0.29" ctrlrange="-8.27 8.27"
              forcerange="-1.547 1.547"/>
    <velocity name="HeadPitch" joint="HeadPitch" kv="0.52" ctrlrange="-7.19 7.19"
              forcerange="-1.532 1.532"/>
    <velocity name="LHipYawPitch" joint="LHipYawPitch" kv="2.6" ctrlrange="-4.16 4.16"
              forcerange="-3.348 3.348"/>
    <velocity name="LHipRoll" joint="LHipRoll" kv="2.3" ctrlrange="-4.16 4.16"
              forcerange="-3.348 3.348"/>
    <velocity name="LHipPitch" joint="LHipPitch" kv="2.3" ctrlrange="-6.40 6.40"
              forcerange="-3.023 3.023"/>
    <velocity name="LKneePitch" joint="LKneePitch" kv="0.76" ctrlrange="-6.40 6.40"
              forcerange="-3.023 3.023"/>
    <velocity name="LAnklePitch" joint="LAnklePitch" kv="0.26" ctrlrange="-6.40 6.40"
              forcerange="-3.023 3.023"/>
    <velocity name="LAnkleRoll" joint="LAnkleRoll" kv="0.23" ctrlrange="-4.16 4.16"
              forcerange="-3.348 3.348"/>
    <velocity name="RHipRoll" joint="RHipRoll" kv="2.3" ctrlrange="-4.16 4.16"
              forcerange="-3.348 3.348"/>
    <velocity name="RHipPitch" joint="RHipPitch" kv="2.3" ctrlrange="-6.40 6.40"
              forcerange="-3.023 3.023"/>
    <velocity name="RKneePitch" joint="RKneePitch" kv="0.76" ctrlrange="-6.40 6.40"
              forcerange="-3.023 3.023"/>
    <velocity name="RAnklePitch" joint="RAnklePitch" kv="0.26" ctrlrange="-6.40 6.40"
              forcerange="-3.023 3.023"/>
    <velocity name="RAnkleRoll" joint="RAnkleRoll" kv="0.23" ctrlrange="-4.16 4.16"
              forcerange="-3.348 3.348"/>
    <velocity name="LShoulderPitch" joint="LShoulderPitch" kv="0.94" ctrlrange="-8.27 8.27"
              forcerange="-1.329 1.329"/>
    <velocity name="LShoulderRoll" joint="LShoulderRoll" kv="0.95" ctrlrange="-7.19 7.19"
              forcerange="-1.7835 1.7835"/>
    <velocity name="LElbowYaw" joint="LElbowYaw" kv="0.13" ctrlrange="-8.27 8.27"
              forcerange="-1.547 1.547"/>
    <velocity name="LElbowRoll" joint="LElbowRoll" kv="0.23" ctrlrange="-7.19 7.19"
              forcerange="-1.532 1.532"/>
    <velocity name="LWristYaw" joint="LWristYaw" kv="0.1" ctrlrange="-24.6 24.6"
              forcerange="-0.4075 0.4075"/>
    <velocity name="LHand" joint="LHand" kv="0.1" ctrlrange="-8.33 8.33"
              forcerange="-0.292 0.292"/>
    <velocity name="RShoulderPitch" joint="RShoulderPitch" kv="0.94" ctrlrange="-8.27 8.27"
              forcerange="-1.329 1.329"/>
    <velocity name="RShoulderRoll" joint="RShoulderRoll" kv="0.95" ctrlrange="-7.19 7.19"
              forcerange="-1.7835 1.7835"/>
    <velocity name="RElbowYaw" joint="RElbowYaw" kv="0.13" ctrlrange="-8.27 8.27"
              forcerange="-1.547 1.547"/>
    <velocity name="RElbowRoll" joint="RElbowRoll" kv="0.23" ctrlrange="-7.19 7.19"
              forcerange="-1.532 1.532"/>
    <velocity name="RWristYaw" joint="RWristYaw" kv="0.1" ctrlrange="-24.6 24.6"
              forcerange="-0.4075 0.4075"/>
    <velocity name="RHand" joint="RHand" kv="0.1" ctrlrange="-8.33 8.33"
              forcerange="-0.292 0.292"/>
  </actuator>

  <keyframe>
    <!-- Joint order: HeadYaw HeadPitch | LHipYawPitch LHipRoll LHipPitch LKneePitch LAnklePitch
         LAnkleRoll | RHipYawPitch ... RAnkleRoll | LShoulderPitch LShoulderRoll LElbowYaw
         LElbowRoll LWristYaw LHand | RShoulderPitch ... RHand. -->
    <key name="home" qpos="0 0
                           0 0 -0.35 0.7 -0.35 0
                           0 0 -0.35 0.7 -0.35 0
                           1.45 0.15 -1.2 -0.4 0 0.3
                           1.45 -0.15 1.2 0.4 0 0.3"/>
  </keyframe>
</mujoco>
