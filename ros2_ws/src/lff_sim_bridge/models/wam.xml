<!--
Barrett WAM, 7 DOF arm, written for this project from the published kinematics in
docs/robots.md (URDF chain of jhu-lcsr/barrett_model, DH from the WAM user manual).

What the file holds (lff_sim_bridge/README.md, "Model files"):
  - joints named like the ROS driver's (wam/base_yaw_joint ...), `range` = joint limits [rad],
    `actuatorfrcrange` = effort limits [N m] (it bounds servo plus gravity compensation);
  - one <velocity> servo per joint, named like its joint: `ctrlrange` = velocity limit [rad/s],
    `forcerange` = effort limit [N m], `kv` = velocity gain [N m s/rad], about
    100 /s times the joint's inertia at home (a velocity time constant of about 10 ms);
  - `damping`: a little joint friction, which passive teach joints feel (small against every
    servo's gain, so a servo still reaches its velocity limit);
  - keyframe "home": the start pose, free of contacts;
  - every moving body has gravcomp="1" and every joint actuatorgravcomp="true", so gravity
    compensation is a motor torque that counts against the effort limit (the Simulation switches
    it off by zeroing body_gravcomp).
Link masses are Barrett's; the geoms are primitives sized like the real shells, and each link's
inertia is that of its main geom with the link's mass (plausible, not published). `armature`
stands for the reflected rotor inertia of the cable drives and is a plausible guess too.
-->
<mujoco model="wam">
  <compiler angle="radian" eulerseq="XYZ" autolimits="true"/>
  <option timestep="0.002" integrator="implicitfast"/>

  <default>
    <joint type="hinge" axis="0 0 1" damping="0.02" actuatorgravcomp="true"/>
    <geom rgba="0.82 0.82 0.85 1" condim="3" friction="0.8 0.01 0.001"/>
    <!-- Shells that only shape the link: the link's mass sits in its main geom. -->
    <default class="shell">
      <geom density="0"/>
    </default>
    <default class="dark">
      <geom rgba="0.25 0.25 0.28 1" density="0"/>
    </default>
  </default>

  <asset>
    <texture name="sky" type="skybox" builtin="gradient" rgb1="0.88 0.92 0.96"
             rgb2="0.5 0.56 0.62" width="64" height="64"/>
  </asset>

  <worldbody>
    <light name="key" pos="1.5 -1.5 3" dir="-0.5 0.5 -1" directional="true"/>
    <geom name="floor" type="plane" size="3 3 0.05" rgba="0.55 0.6 0.65 1"/>

    <body name="wam/base_link" pos="0 0 0">
      <geom name="wam/base" class="dark" type="box" size="0.12 0.12 0.07" pos="0 0 0.07"/>

      <body name="wam/shoulder_yaw_link" pos="0 0 0.346" gravcomp="1">
        <joint name="wam/base_yaw_joint" range="-2.6 2.6" actuatorfrcrange="-60 60" armature="0.5"/>
        <geom name="wam/shoulder_column" type="cylinder" size="0.1 0.07" pos="0 0 -0.13"
              mass="10.768"/>
        <geom name="wam/shoulder_yoke_left" class="shell" type="box" size="0.06 0.02 0.09"
              pos="0 0.115 -0.02"/>
        <geom name="wam/shoulder_yoke_right" class="shell" type="box" size="0.06 0.02 0.09"
              pos="0 -0.115 -0.02"/>

        <body name="wam/shoulder_pitch_link" pos="0 0 0" euler="-1.5707963 0 0" gravcomp="1">
          <joint name="wam/shoulder_pitch_joint" range="-1.985 1.985" actuatorfrcrange="-60 60"
                 armature="0.5"/>
          <geom name="wam/shoulder_pitch_housing" type="capsule" size="0.07 0.06" mass="3.875"/>

          <body name="wam/upper_arm_link" pos="0 0 0" euler="1.5707963 0 0" gravcomp="1">
            <joint name="wam/shoulder_yaw_joint" range="-2.8 2.8" actuatorfrcrange="-45 45"
                   armature="0.3"/>
            <geom name="wam/upper_arm" type="capsule" fromto="0 0 0.13 0 0 0.45" size="0.05"
                  mass="1.802"/>
            <geom name="wam/elbow_mount" class="shell" type="capsule"
                  fromto="0 0 0.45 0.045 0 0.5" size="0.045"/>

            <body name="wam/forearm_link" pos="0.045 0 0.55" euler="-1.5707963 0 0" gravcomp="1">
              <joint name="wam/elbow_pitch_joint" range="-0.9 3.1415927" actuatorfrcrange="-30 30"
                     armature="0.2"/>
              <geom name="wam/elbow_housing" class="dark" type="cylinder" size="0.05 0.05"/>
              <geom name="wam/forearm" type="capsule" fromto="-0.045 -0.07 0 -0.045 -0.2 0"
                    size="0.04" mass="2.4"/>

              <body name="wam/wrist_yaw_link" pos="-0.045 -0.3 0" euler="1.5707963 0 0"
                    gravcomp="1">
                <joint name="wam/wrist_yaw_joint" range="-4.55 1.25" actuatorfrcrange="-10 10"
                       armature="0.05"/>
                <geom name="wam/wrist_yaw_housing" class="dark" type="cylinder" size="0.04 0.02"
                      pos="0 0 -0.02" mass="0.124"/>

                <body name="wam/wrist_pitch_link" pos="0 0 0" euler="-1.5707963 0 0" gravcomp="1">
                  <joint name="wam/wrist_pitch_joint" range="-1.5707 1.5707"
                         actuatorfrcrange="-10 10" armature="0.05"/>
                  <geom name="wam/wrist_pitch_ball" type="sphere" size="0.04" mass="0.418"/>

                  <body name="wam/wrist_palm_link" pos="0 0 0" euler="1.5707963 0 0" gravcomp="1">
                    <joint name="wam/palm_yaw_joint" range="-3.0 3.0" actuatorfrcrange="-10 10"
                           armature="0.02"/>
                    <geom name="wam/palm" class="dark" type="cylinder" size="0.04 0.008"
                          pos="0 0 0.055" mass="0.069"/>
                    <site name="wam/tool" pos="0 0 0.06" size="0.01" rgba="1 0.5 0 1"/>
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
    <exclude body1="wam/base_link" body2="wam/shoulder_yaw_link"/>
    <!-- Links on either side of the spherical wrist share its centre; the real wrist's shells
         keep them apart over the whole range. -->
    <exclude body1="wam/wrist_yaw_link" body2="wam/wrist_palm_link"/>
  </contact>

  <actuator>
    <velocity name="wam/base_yaw_joint" joint="wam/base_yaw_joint" kv="140"
              ctrlrange="-2.0 2.0" forcerange="-60 60"/>
    <velocity name="wam/shoulder_pitch_joint" joint="wam/shoulder_pitch_joint" kv="180"
              ctrlrange="-2.0 2.0" forcerange="-60 60"/>
    <velocity name="wam/shoulder_yaw_joint" joint="wam/shoulder_yaw_joint" kv="47"
              ctrlrange="-2.0 2.0" forcerange="-45 45"/>
    <velocity name="wam/elbow_pitch_joint" joint="wam/elbow_pitch_joint" kv="31"
              ctrlrange="-2.0 2.0" forcerange="-30 30"/>
    <velocity name="wam/wrist_yaw_joint" joint="wam/wrist_yaw_joint" kv="5"
              ctrlrange="-2.0 2.0" forcerange="-10 10"/>
    <velocity name="wam/wrist_pitch_joint" joint="wam/wrist_pitch_joint" kv="5.1"
              ctrlrange="-2.0 2.0" forcerange="-10 10"/>
    <velocity name="wam/palm_yaw_joint" joint="wam/palm_yaw_joint" kv="2"
              ctrlrange="-2.0 2.0" forcerange="-10 10"/>
  </actuator>

  <keyframe>
    <!-- Upper arm leaning forward, forearm bent down in front: the hand about 0.6 m ahead of
         the base and 0.55 m above the floor. -->
    <key name="home" qpos="0 0.6 0 1.7 0 0.5 0"/>
  </keyframe>
</mujoco>
