<!--
The UR5 peg-in-hole scene for teaching ([HDM20] Sect. IV-A, Fig. 4): the same hole (the task
builds the bore), the UR5 turned away, and the teaching device: a copy of the robot's gripper
holding the same peg, with the same tip offset from its marker frame, held by a person's hand.

The hand is a mocap body ("hand", moved by the person through Simulation.set_mocap, the sim
node's /lff/mocap topic); the device is a free body held to it by the weld "grip" whose softness
(solref 0.02 s, damping ratio 1) stands for the fingers' compliance: pushed against the hole the
device lags its hand by millimetres and tilts, as a held tool does. The device is gravity
compensated (the hand carries it). Site device_tip, the centre of the peg's end face, is what
the motion capture tracks; with the hand at its scene pose the device's peg is vertical, its
tip 20 mm above the block, 30 mm to -y of the hole's axis: the robot's start.
-->
<mujoco model="peg_in_hole_teach">
  <include file="ur5.xml"/>

  <worldbody>
    <geom name="table" type="box" pos="0.5 0.11 0.05" size="0.2 0.2 0.05"
          rgba="0.55 0.45 0.35 1"/>
    <geom name="hole_floor" type="box" pos="0.5 0.11 0.105" size="0.06 0.06 0.005"
          rgba="0.45 0.5 0.55 1" friction="0.3 0.005 0.0001"/>
    <site name="hole_bottom" pos="0.5 0.11 0.11" size="0.002" rgba="0 0.8 0 1"/>

    <body name="hand" mocap="true" pos="0.5 0.08 0.27">
      <geom name="hand" type="sphere" size="0.012" contype="0" conaffinity="0"
            rgba="0.9 0.75 0.6 0.5"/>
    </body>
    <body name="device" pos="0.5 0.08 0.27" gravcomp="1">
      <freejoint name="device"/>
      <geom name="device_body" type="box" size="0.03 0.045 0.02" pos="0 0 -0.02" mass="0.15"
            rgba="0.2 0.5 0.8 1"/>
      <geom name="device_finger_left" type="box" size="0.012 0.006 0.025"
            pos="0 0.011 -0.065" mass="0.03" rgba="0.2 0.5 0.8 1"/>
      <geom name="device_finger_right" type="box" size="0.012 0.006 0.025"
            pos="0 -0.011 -0.065" mass="0.03" rgba="0.2 0.5 0.8 1"/>
      <geom name="device_peg" type="cylinder" size="0.005 0.025" pos="0 0 -0.095" mass="0.05"
            rgba="0.8 0.82 0.85 1" friction="0.3 0.005 0.0001"/>
      <site name="device_tip" pos="0 0 -0.12" size="0.002" rgba="1 0 0 1"/>
    </body>
  </worldbody>

  <equality>
    <weld name="grip" body1="hand" body2="device" solref="0.01 1"/>
  </equality>
</mujoco>
