<!--
UR5 peg-in-hole ([HDM20] Sect. IV): the UR5 with a passive compliant wrist, a parallel gripper
and a 10 mm peg (soft_wrist.xml, attached to the flange by the task) above a block with a
round hole, no chamfer. lff_sim_bridge/tasks/peg_in_hole.py documents the task and builds the
bore: 32 convex wedges (meshes) between the hole's radius and 60 mm, 20 mm deep, whose inner
faces are tangent to the hole's circle, so the clearance is a parameter of the task
(PegInHole.clearance) and not of this file.

Numbers: the hole's axis is vertical at x 0.50, y 0.11 (under the UR5's flange at its home
pose); the block's top face (the hole's mouth) is at z 0.13, the hole's bottom at 0.11 (the
floor plate's top face). The table (top at 0.10) holds both. Site hole_bottom marks the centre
of the hole's bottom: where the peg's tip is when the peg is fully inserted.
-->
<mujoco model="peg_in_hole">
  <include file="ur5.xml"/>

  <worldbody>
    <geom name="table" type="box" pos="0.5 0.11 0.05" size="0.2 0.2 0.05"
          rgba="0.55 0.45 0.35 1"/>
    <geom name="hole_floor" type="box" pos="0.5 0.11 0.105" size="0.06 0.06 0.005"
          rgba="0.45 0.5 0.55 1" friction="0.3 0.005 0.0001"/>
    <site name="hole_bottom" pos="0.5 0.11 0.11" size="0.002" rgba="0 0.8 0 1"/>
  </worldbody>
</mujoco>
