<!--
Rethink Robotics Baxter: two 7 DOF arms, the head pan joint and an electric parallel gripper on
each hand, written for this project from the published kinematics in docs/robots.md
(RethinkRobotics baxter_common baxter_description, rethink_ee_description's electric gripper).
The pedestal and the torso are fixed to the world, the torso frame ("base") 0.93 m above the
floor; head_nod is not modelled.

The grippers: two driven fingers per hand (l_gripper_l_finger_joint, l_gripper_r_finger_joint,
r_gripper_..., the driver's names), each a slide joint along the hand's y with its own velocity
servo (units m, m/s, N), 0 = closed (inner faces 20 mm apart), 0.04 m = open (100 mm apart).
The real gripper's fingers travel 20.8 mm each and are mounted in one of several slots per object;
the model's fingers travel 40 mm so that one setting grasps both objects of the grasp task (a
50 mm cuboid, a 70 mm mug). kv = 100 N s/m (a blocked finger whose servo reference is 15 mm
ahead pushes with its 20 N effort limit), velocity limit 0.1 m/s, finger pads friction 1.2.
Sites `<side>_gripper_l_tip` / `_r_tip` mark the pads' centres near the fingertips.

What the file holds (lff_sim_bridge/README.md, "Model files"):
  - joints named like the ROS driver's (left_s0 ... right_w2, head_pan), `range` = joint limits
    [rad], `actuatorfrcrange` = effort limits [N m] (it bounds servo plus gravity compensation);
  - one <velocity> servo per joint, named like its joint: `ctrlrange` = velocity limit [rad/s],
    `forcerange` = effort limit [N m], `kv` = velocity gain [N m s/rad], about
    100 /s times the joint's inertia at home (a velocity time constant of about 10 ms);
  - `damping`: a little joint friction, which passive teach joints feel (small against every
    servo's gain, so a servo still reaches its velocity limit);
  - keyframe "home": Baxter's "neutral" pose, free of contacts;
  - every moving body has gravcomp="1" and every joint actuatorgravcomp="true".
Link masses are the URDF's (the hand is a separate body fixed to the wrist); the geoms are
primitives sized like the real shells, and each link's inertia is that of its main geom with the
link's mass (plausible, not published). `armature` stands for the reflected rotor inertia of the
series elastic actuators (a plausible guess). The two arms differ only in the mount (y and yaw
mirrored) and in the ROS prefix.
-->
<mujoco model="baxter">
  <compiler angle="radian" eulerseq="XYZ" autolimits="true"/>
  <option timestep="0.002" integrator="implicitfast"/>

  <default>
    <joint type="hinge" axis="0 0 1" damping="0.02" actuatorgravcomp="true"/>
    <geom rgba="0.75 0.12 0.12 1" condim="3" friction="0.8 0.01 0.001"/>
    <default class="shell">
      <geom rgba="0.2 0.2 0.22 1" density="0"/>
    </default>
    <default class="big">
      <joint armature="0.2" actuatorfrcrange="-50 50"/>
    </default>
    <default class="small">
      <joint armature="0.05" actuatorfrcrange="-15 15"/>
    </default>
    <default class="finger">
      <joint type="slide" armature="0.05" damping="0.5" actuatorfrcrange="-20 20"/>
      <geom type="box" size="0.01 0.005 0.05" mass="0.02" friction="1.2 0.01 0.001"
            rgba="0.2 0.2 0.22 1"/>
    </default>
  </default>

  <asset>
    <texture name="sky" type="skybox" builtin="gradient" rgb1="0.88 0.92 0.96"
             rgb2="0.5 0.56 0.62" width="64" height="64"/>
  </asset>

  <worldbody>
    <light name="key" pos="2 -2 3.5" dir="-0.5 0.5 -1" directional="true"/>
    <geom name="floor" type="plane" size="3 3 0.05" rgba="0.55 0.6 0.65 1"/>

    <body name="base" pos="0 0 0.93">
      <geom name="pedestal_foot" class="shell" type="box" size="0.3 0.3 0.04" pos="0 0 -0.89"/>
      <geom name="pedestal" class="shell" type="cylinder" size="0.09 0.4" pos="0 0 -0.45"/>
      <geom name="torso" class="shell" type="box" size="0.13 0.14 0.27" pos="-0.04 0 0.22"
            rgba="0.75 0.12 0.12 1"/>
      <geom name="neck" class="shell" type="cylinder" size="0.04 0.07" pos="0.06 0 0.56"/>

      <body name="head" pos="0.06 0 0.686" gravcomp="1">
        <joint name="head_pan" range="-1.3963 1.3963" actuatorfrcrange="-10 10" armature="0.02"/>
        <geom name="head_screen" type="box" size="0.015 0.14 0.09" pos="0.1 0 0" mass="0.548"
              rgba="0.2 0.2 0.22 1"/>
      </body>

      <body name="left_arm_mount" pos="0.024645 0.219645 0.118588" euler="0 0 0.7854">
        <body name="left_upper_shoulder" pos="0.055695 0 0.011038" gravcomp="1">
          <joint name="left_s0" class="big" range="-1.70168 1.70168"/>
          <geom name="left_upper_shoulder" type="capsule" fromto="0 0 0.03 0 0 0.19" size="0.07"
                mass="5.7"/>
          <body name="left_lower_shoulder" pos="0.069 0 0.27035" euler="-1.5707963 0 0"
                gravcomp="1">
            <joint name="left_s1" class="big" range="-2.147 1.047"/>
            <geom name="left_lower_shoulder" type="cylinder" size="0.065 0.07" mass="3.227"
                  rgba="0.2 0.2 0.22 1"/>
            <body name="left_upper_elbow" pos="0.102 0 0" euler="1.5707963 0 1.5707963"
                  gravcomp="1">
              <joint name="left_e0" class="big" range="-3.05418 3.05418"/>
              <geom name="left_upper_elbow" type="capsule" fromto="0 0 0.03 0 0 0.2" size="0.06"
                    mass="4.313"/>
              <body name="left_lower_elbow" pos="0.069 0 0.26242" euler="-1.5707963 -1.5707963 0"
                    gravcomp="1">
                <joint name="left_e1" class="big" range="-0.05 2.618"/>
                <geom name="left_lower_elbow" type="cylinder" size="0.06 0.06" mass="2.072"
                      rgba="0.2 0.2 0.22 1"/>
                <body name="left_upper_forearm" pos="0.10359 0 0" euler="1.5707963 0 1.5707963"
                      gravcomp="1">
                  <joint name="left_w0" class="small" range="-3.059 3.059"/>
                  <geom name="left_upper_forearm" type="capsule" fromto="0 0 0.03 0 0 0.2"
                        size="0.05" mass="2.247"/>
                  <body name="left_lower_forearm" pos="0.01 0 0.2707"
                        euler="-1.5707963 -1.5707963 0" gravcomp="1">
                    <joint name="left_w1" class="small" range="-1.5708 2.094"/>
                    <geom name="left_lower_forearm" type="cylinder" size="0.05 0.05" mass="1.61"
                          rgba="0.2 0.2 0.22 1"/>
                    <body name="left_wrist" pos="0.115975 0 0" euler="1.5707963 0 1.5707963"
                          gravcomp="1">
                      <joint name="left_w2" class="small" range="-3.059 3.059"/>
                      <geom name="left_wrist" type="cylinder" size="0.04 0.035" pos="0 0 0.045"
                            mass="0.351"/>
                      <body name="left_hand" pos="0 0 0.11355" gravcomp="1">
                        <geom name="left_hand" type="box" size="0.03 0.05 0.015"
                              pos="0 0 -0.015" mass="0.191" rgba="0.2 0.2 0.22 1"/>
                        <site name="left_gripper" pos="0 0 0" size="0.01" rgba="1 0.5 0 1"/>
                        <!-- Rethink electric parallel gripper: two driven fingers sliding along the hand's y
                             (0 closed, inner faces 20 mm apart; open 100 mm apart). -->
                        <body name="left_gripper_l_finger" gravcomp="1">
                          <joint name="l_gripper_l_finger_joint" class="finger" axis="0 1 0" range="0 0.04"/>
                          <geom name="left_gripper_l_finger" class="finger" pos="0 0.015 0.05"/>
                          <site name="left_gripper_l_tip" pos="0 0.01 0.09" size="0.005" rgba="0 0.6 1 1"/>
                        </body>
                        <body name="left_gripper_r_finger" gravcomp="1">
                          <joint name="l_gripper_r_finger_joint" class="finger" axis="0 1 0" range="-0.04 0"/>
                          <geom name="left_gripper_r_finger" class="finger" pos="0 -0.015 0.05"/>
                          <site name="left_gripper_r_tip" pos="0 -0.01 0.09" size="0.005" rgba="0 0.6 1 1"/>
                        </body>
                      </body>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>

      <body name="right_arm_mount" pos="0.024645 -0.219645 0.118588" euler="0 0 -0.7854">
        <body name="right_upper_shoulder" pos="0.055695 0 0.011038" gravcomp="1">
          <joint name="right_s0" class="big" range="-1.70168 1.70168"/>
          <geom name="right_upper_shoulder" type="capsule" fromto="0 0 0.03 0 0 0.19" size="0.07"
                mass="5.7"/>
          <body name="right_lower_shoulder" pos="0.069 0 0.27035" euler="-1.5707963 0 0"
                gravcomp="1">
            <joint name="right_s1" class="big" range="-2.147 1.047"/>
            <geom name="right_lower_shoulder" type="cylinder" size="0.065 0.07" mass="3.227"
                  rgba="0.2 0.2 0.22 1"/>
            <body name="right_upper_elbow" pos="0.102 0 0" euler="1.5707963 0 1.5707963"
                  gravcomp="1">
              <joint name="right_e0" class="big" range="-3.05418 3.05418"/>
              <geom name="right_upper_elbow" type="capsule" fromto="0 0 0.03 0 0 0.2" size="0.06"
                    mass="4.313"/>
              <body name="right_lower_elbow" pos="0.069 0 0.26242"
                    euler="-1.5707963 -1.5707963 0" gravcomp="1">
                <joint name="right_e1" class="big" range="-0.05 2.618"/>
                <geom name="right_lower_elbow" type="cylinder" size="0.06 0.06" mass="2.072"
                      rgba="0.2 0.2 0.22 1"/>
                <body name="right_upper_forearm" pos="0.10359 0 0" euler="1.5707963 0 1.5707963"
                      gravcomp="1">
                  <joint name="right_w0" class="small" range="-3.059 3.059"/>
                  <geom name="right_upper_forearm" type="capsule" fromto="0 0 0.03 0 0 0.2"
                        size="0.05" mass="2.247"/>
                  <body name="right_lower_forearm" pos="0.01 0 0.2707"
                        euler="-1.5707963 -1.5707963 0" gravcomp="1">
                    <joint name="right_w1" class="small" range="-1.5708 2.094"/>
                    <geom name="right_lower_forearm" type="cylinder" size="0.05 0.05" mass="1.61"
                          rgba="0.2 0.2 0.22 1"/>
                    <body name="right_wrist" pos="0.115975 0 0" euler="1.5707963 0 1.5707963"
                          gravcomp="1">
                      <joint name="right_w2" class="small" range="-3.059 3.059"/>
                      <geom name="right_wrist" type="cylinder" size="0.04 0.035" pos="0 0 0.045"
                            mass="0.351"/>
                      <body name="right_hand" pos="0 0 0.11355" gravcomp="1">
                        <geom name="right_hand" type="box" size="0.03 0.05 0.015"
                              pos="0 0 -0.015" mass="0.191" rgba="0.2 0.2 0.22 1"/>
                        <site name="right_gripper" pos="0 0 0" size="0.01" rgba="1 0.5 0 1"/>
                        <!-- Rethink electric parallel gripper: two driven fingers sliding along the hand's y
                             (0 closed, inner faces 20 mm apart; open 100 mm apart). -->
                        <body name="right_gripper_l_finger" gravcomp="1">
                          <joint name="r_gripper_l_finger_joint" class="finger" axis="0 1 0" range="0 0.04"/>
                          <geom name="right_gripper_l_finger" class="finger" pos="0 0.015 0.05"/>
                          <site name="right_gripper_l_tip" pos="0 0.01 0.09" size="0.005" rgba="0 0.6 1 1"/>
                        </body>
                        <body name="right_gripper_r_finger" gravcomp="1">
                          <joint name="r_gripper_r_finger_joint" class="finger" axis="0 1 0" range="-0.04 0"/>
                          <geom name="right_gripper_r_finger" class="finger" pos="0 -0.015 0.05"/>
                          <site name="right_gripper_r_tip" pos="0 -0.01 0.09" size="0.005" rgba="0 0.6 1 1"/>
                        </body>
                      </body>
                    </body>
                  </body>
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
    <exclude body1="base" body2="head"/>
    <exclude body1="base" body2="left_upper_shoulder"/>
    <exclude body1="base" body2="right_upper_shoulder"/>
  </contact>

  <actuator>
    <velocity name="head_pan" joint="head_pan" kv="2.9" ctrlrange="-1.0 1.0" forcerange="-10 10"/>
    <velocity name="left_s0" joint="left_s0" kv="310" ctrlrange="-1.5 1.5" forcerange="-50 50"/>
    <velocity name="left_s1" joint="left_s1" kv="260" ctrlrange="-1.5 1.5" forcerange="-50 50"/>
    <velocity name="left_e0" joint="left_e0" kv="65" ctrlrange="-1.5 1.5" forcerange="-50 50"/>
    <velocity name="left_e1" joint="left_e1" kv="67" ctrlrange="-1.5 1.5" forcerange="-50 50"/>
    <velocity name="left_w0" joint="left_w0" kv="7.4" ctrlrange="-4.0 4.0" forcerange="-15 15"/>
    <velocity name="left_w1" joint="left_w1" kv="7" ctrlrange="-4.0 4.0" forcerange="-15 15"/>
    <velocity name="left_w2" joint="left_w2" kv="5" ctrlrange="-4.0 4.0" forcerange="-15 15"/>
    <velocity name="l_gripper_l_finger_joint" joint="l_gripper_l_finger_joint" kv="100"
              ctrlrange="-0.1 0.1" forcerange="-20 20"/>
    <velocity name="l_gripper_r_finger_joint" joint="l_gripper_r_finger_joint" kv="100"
              ctrlrange="-0.1 0.1" forcerange="-20 20"/>
    <velocity name="right_s0" joint="right_s0" kv="310" ctrlrange="-1.5 1.5" forcerange="-50 50"/>
    <velocity name="right_s1" joint="right_s1" kv="260" ctrlrange="-1.5 1.5" forcerange="-50 50"/>
    <velocity name="right_e0" joint="right_e0" kv="65" ctrlrange="-1.5 1.5" forcerange="-50 50"/>
    <velocity name="right_e1" joint="right_e1" kv="67" ctrlrange="-1.5 1.5" forcerange="-50 50"/>
    <velocity name="right_w0" joint="right_w0" kv="7.4" ctrlrange="-4.0 4.0" forcerange="-15 15"/>
    <velocity name="right_w1" joint="right_w1" kv="7" ctrlrange="-4.0 4.0" forcerange="-15 15"/>
    <velocity name="right_w2" joint="right_w2" kv="5" ctrlrange="-4.0 4.0" forcerange="-15 15"/>
    <velocity name="r_gripper_l_finger_joint" joint="r_gripper_l_finger_joint" kv="100"
              ctrlrange="-0.1 0.1" forcerange="-20 20"/>
    <velocity name="r_gripper_r_finger_joint" joint="r_gripper_r_finger_joint" kv="100"
              ctrlrange="-0.1 0.1" forcerange="-20 20"/>
  </actuator>

  <keyframe>
    <!-- Baxter's "neutral" pose (baxter_interface move_to_neutral), head facing forward, grippers
         open; joint order as in the file: head_pan, left s0 s1 e0 e1 w0 w1 w2, its fingers l r,
         right s0 ... w2, its fingers l r. -->
    <key name="home"
         qpos="0  0 -0.55 0 0.75 0 1.26 0 0.04 -0.04  0 -0.55 0 0.75 0 1.26 0 0.04 -0.04"/>
  </keyframe>
</mujoco>
