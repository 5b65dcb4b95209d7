<!--
The compliant wrist, the parallel gripper and the 10 mm peg of the UR5 peg-in-hole task
([HDM20] Sect. IV-A: a passive compliant wrist between the UR5's flange and a Robotiq 2F-85,
the peg fixed in the fingers by a jig). Not a robot file of its own: the peg_in_hole task
attaches its body "mount" to the UR5's flange site tool0 with the prefix "wrist/" (so the joints
are wrist/x ... and the tip's site wrist/peg_tip) (lff_sim_bridge/tasks/peg_in_hole.py,
PegInHole.edit_scene), rotated so that this file's frame is the world's at the task's start
(z up, the peg pointing down -z).

The wrist (5 DOF, springs and dampers, passive: no actuator):
  - a rigid mount (25 mm) on the flange, then the compliant body, whose joints sit at the
    wrist's compliance centre 40 mm below the flange:
      x, y     slides   stiffness 3000 N/m, damping 35 N s/m, range +-5 mm
      z        slide    stiffness 3000 N/m, damping 35 N s/m, range +-5 mm
      rx, ry   hinges   stiffness 12 N m/rad, damping 0.2 N m s/rad, range +-0.3 rad
    (yaw about the peg's axis is left rigid: a round peg does not care); stiff limits
    (solreflimit 0.002 s) stand for the housing's end stops;
  - moving mass 0.9 kg (compliant housing 0.25, gripper 0.6, peg 0.05): translations about
    9 Hz with damping ratio 0.34;
  - gravcomp="1": the wrist's preloaded springs carry the gripper's weight, so its rest pose
    is the springs' zero (the arm's motors carry the weight through actuatorgravcomp).
  The tip is 0.15 m below the compliance centre: a push of 1 N sideways at the tip tilts the
  peg 0.7 deg and slides it 0.3 mm, about 2.2 mm at the tip; pressed onto the block with
  friction 0.3 it trails the flange by millimetres. On contact the peg tilts and slides instead
  of jamming. (A softer first choice, 1500 N/m and 4 N m/rad, left the tip 3-6 mm behind a
  flange sliding on the block, never reaching the hole: lff_sim_bridge README, "Peg in hole".)
The gripper: a palm and two fingers (boxes) closed on the peg; the peg is a cylinder of radius
5 mm, 50 mm long, 30 mm of it below the fingertips (the tip 0.19 m below the flange), flat-ended (no chamfer). Site peg_tip is the
centre of its end face: what the motion capture tracks (the task's tracked site).
-->
<mujoco model="soft_wrist">
  <default>
    <geom rgba="0.25 0.25 0.28 1" condim="3" friction="0.3 0.005 0.0001"/>
  </default>
  <worldbody>
    <body name="mount" gravcomp="1">
      <geom name="mount" type="cylinder" size="0.035 0.0125" pos="0 0 -0.0125"
            mass="0.2" rgba="0.3 0.3 0.3 1"/>
      <body name="soft" pos="0 0 -0.04" gravcomp="1">
        <joint name="x" type="slide" axis="1 0 0" stiffness="3000" damping="35"
               range="-0.005 0.005" armature="0.01" solreflimit="0.002 1"/>
        <joint name="y" type="slide" axis="0 1 0" stiffness="3000" damping="35"
               range="-0.005 0.005" armature="0.01" solreflimit="0.002 1"/>
        <joint name="z" type="slide" axis="0 0 1" stiffness="3000" damping="35"
               range="-0.005 0.005" armature="0.01" solreflimit="0.002 1"/>
        <joint name="rx" type="hinge" axis="1 0 0" stiffness="12" damping="0.2"
               range="-0.3 0.3" armature="0.0005" solreflimit="0.002 1"/>
        <joint name="ry" type="hinge" axis="0 1 0" stiffness="12" damping="0.2"
               range="-0.3 0.3" armature="0.0005" solreflimit="0.002 1"/>
        <geom name="housing" type="cylinder" size="0.033 0.015" pos="0 0 -0.005"
              mass="0.25" rgba="0.85 0.45 0.15 1"/>
        <body name="gripper" pos="0 0 -0.03" gravcomp="1">
          <geom name="palm" type="box" size="0.03 0.045 0.02" pos="0 0 -0.02" mass="0.4"
                rgba="0.15 0.15 0.17 1"/>
          <geom name="finger_left" type="box" size="0.012 0.006 0.025" pos="0 0.011 -0.065"
                mass="0.1"/>
          <geom name="finger_right" type="box" size="0.012 0.006 0.025" pos="0 -0.011 -0.065"
                mass="0.1"/>
          <body name="peg" pos="0 0 -0.095" gravcomp="1">
            <geom name="peg" type="cylinder" size="0.005 0.025" mass="0.05"
                  rgba="0.8 0.82 0.85 1" friction="0.3 0.005 0.0001"/>
            <site name="peg_tip" pos="0 0 -0.025" size="0.002" rgba="1 0 0 1"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
