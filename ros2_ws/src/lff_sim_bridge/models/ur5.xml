<!--
Universal Robots UR5, 6 DOF arm, written for this project from the published kinematics in
docs/robots.md (ros-industrial universal_robot ur_description, config/ur5; with all
joints at 0 the arm is stretched out horizontally along +x).

What the file holds (lff_sim_bridge/README.md, "Model files"):
  - joints named like the ROS driver's (shoulder_pan_joint ...), `range` = joint limits [rad],
    `actuatorfrcrange` = effort limits [N m] (it bounds servo plus gravity compensation);
  - one <velocity> servo per joint, named like its joint: `ctrlrange` = velocity limit [rad/s],
    `forcerange` = effort limit [N m], `kv` = velocity gain [N m s/rad], about
    100 /s times the joint's inertia at home (a velocity time constant of about 10 ms);
  - `damping`: a little joint friction, which passive teach joints feel (small against every
    servo's gain, so a servo still reaches its velocity limit);
  - keyframe "home": the start pose, free of contacts;
  - every moving body has gravcomp="1" and every joint actuatorgravcomp="true".
Link masses are the URDF's; the geoms are primitives sized like the real housings, and each
link's inertia is that of its main geom with the link's mass (plausible, not published).
`armature` stands for the reflected rotor inertia of the harmonic drives (a plausible guess).
-->
<mujoco model="ur5">
  <compiler angle="radian" eulerseq="XYZ" autolimits="true"/>
  <option timestep="0.002" integrator="implicitfast"/>

  <default>
    <joint type="hinge" axis="0 1 0" damping="0.02" actuatorgravcomp="true"/>
    <geom rgba="0.7 0.75 0.8 1" condim="3" friction="0.8 0.01 0.001"/>
    <!-- Shells that only shape the link: the link's mass sits in its main geom. -->
    <default class="shell">
      <geom density="0"/>
    </default>
    <default class="joint_cap">
      <geom rgba="0.2 0.35 0.6 1" density="0"/>
    </default>
  </default>

  <asset>
    <texture name="sky" type="skybox" builtin="gradient" rgb1="0.88 0.92 0.96"
             rgb2="0.5 0.56 0.62" width="64" height="64"/>
  </asset>

  <worldbody>
    <light name="key" pos="1.5 -1.5 3" dir="-0.5 0.5 -1" directional="true"/>
    <geom name="floor" type="plane" size="3 3 0.05" rgba="0.55 0.6 0.65 1"/>

    <body name="base_link" pos="0 0 0">
      <geom name="base" class="joint_cap" type="cylinder" size="0.065 0.04" pos="0 0 0.04"/>

      <body name="shoulder_link" pos="0 0 0.089159" gravcomp="1">
        <joint name="shoulder_pan_joint" axis="0 0 1" range="-6.2831853 6.2831853"
               actuatorfrcrange="-150 150" armature="0.3"/>
        <geom name="shoulder" type="cylinder" size="0.06 0.06" mass="3.7"/>

        <body name="upper_arm_link" pos="0 0.13585 0" euler="0 1.5707963 0" gravcomp="1">
          <joint name="shoulder_lift_joint" range="-6.2831853 6.2831853"
                 actuatorfrcrange="-150 150" armature="0.3"/>
          <geom name="shoulder_lift_cap" class="joint_cap" type="cylinder" size="0.06 0.06"
                euler="1.5707963 0 0"/>
          <geom name="upper_arm" type="capsule" fromto="0 0 0.07 0 0 0.36" size="0.045"
                mass="8.393"/>
          <geom name="elbow_cap" class="joint_cap" type="cylinder" size="0.055 0.055"
                pos="0 0 0.425" euler="1.5707963 0 0"/>

          <body name="forearm_link" pos="0 -0.1197 0.425" gravcomp="1">
            <joint name="elbow_joint" range="-3.1415927 3.1415927" actuatorfrcrange="-150 150"
                   armature="0.2"/>
            <geom name="elbow" class="shell" type="cylinder" size="0.05 0.045"
                  euler="1.5707963 0 0"/>
            <geom name="forearm" type="capsule" fromto="0 0 0.06 0 0 0.33" size="0.038"
                  mass="2.275"/>

            <body name="wrist_1_link" pos="0 0 0.39225" euler="0 1.5707963 0" gravcomp="1">
              <joint name="wrist_1_joint" range="-6.2831853 6.2831853" actuatorfrcrange="-28 28"
                     armature="0.05"/>
              <geom name="wrist_1" class="joint_cap" type="cylinder" size="0.04 0.045"
                    euler="1.5707963 0 0" mass="1.219"/>

              <body name="wrist_2_link" pos="0 0.093 0" gravcomp="1">
                <joint name="wrist_2_joint" axis="0 0 1" range="-6.2831853 6.2831853"
                       actuatorfrcrange="-28 28" armature="0.05"/>
                <geom name="wrist_2" class="joint_cap" type="cylinder" size="0.04 0.04"
                      mass="1.219"/>

                <body name="wrist_3_link" pos="0 0 0.09465" gravcomp="1">
                  <joint name="wrist_3_joint" range="-6.2831853 6.2831853"
                         actuatorfrcrange="-28 28" armature="0.02"/>
                  <geom name="wrist_3" class="joint_cap" type="cylinder" size="0.04 0.03"
                        euler="1.5707963 0 0" mass="0.1879"/>
                  <geom name="flange" class="shell" type="cylinder" size="0.035 0.01"
                        pos="0 0.07 0" euler="1.5707963 0 0" rgba="0.3 0.3 0.3 1"/>
                  <site name="tool0" pos="0 0.0823 0" euler="0 0 1.5707963" size="0.01"
                        rgba="1 0.5 0 1"/>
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
    <exclude body1="base_link" body2="shoulder_link"/>
  </contact>

  <actuator>
    <velocity name="shoulder_pan_joint" joint="shoulder_pan_joint" kv="100"
              ctrlrange="-3.1415927 3.1415927" forcerange="-150 150"/>
    <velocity name="shoulder_lift_joint" joint="shoulder_lift_joint" kv="220"
              ctrlrange="-3.1415927 3.1415927" forcerange="-150 150"/>
    <velocity name="elbow_joint" joint="elbow_joint" kv="73"
              ctrlrange="-3.1415927 3.1415927" forcerange="-150 150"/>
    <velocity name="wrist_1_joint" joint="wrist_1_joint" kv="5.4"
              ctrlrange="-3.1415927 3.1415927" forcerange="-28 28"/>
    <velocity name="wrist_2_joint" joint="wrist_2_joint" kv="5.1"
              ctrlrange="-3.1415927 3.1415927" forcerange="-28 28"/>
    <velocity name="wrist_3_joint" joint="wrist_3_joint" kv="2"
              ctrlrange="-3.1415927 3.1415927" forcerange="-28 28"/>
  </actuator>

  <keyframe>
    <!-- The usual UR "home": upper arm up, forearm horizontal, tool pointing down. -->
    <key name="home" qpos="0 -1.5707963 1.5707963 -1.5707963 -1.5707963 0"/>
  </keyframe>
</mujoco>
