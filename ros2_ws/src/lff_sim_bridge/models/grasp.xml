<!--
The grasp scene ([XLZ19] Sect. V-A): Baxter (with its electric grippers) before a table with a
cuboid and a mug on it. The task (lff_sim_bridge.tasks.grasp) puts the target object at the
table's centre and the other at the table's far corner, out of the gripper's way; the right
gripper starts 0.25 m above and behind the target, pointing down, its fingers closing across
the world's y.

  table     top at z 0.76 m, 0.60 x 0.70 m, centred on the target (0.72, -0.46)
  cuboid    0.05 x 0.05 x 0.10 m, 0.2 kg, standing
  mug       outer diameter 70 mm (a 12-sided wall, 5 mm thick), 0.10 m tall, 0.25 kg, the
            handle towards +x (away from the robot)
Friction: objects on the table 0.8, finger pads on objects 1.2 (the pads' own value, MuJoCo
takes the larger). The objects' start poses are the task's (its reset), not this file's.
-->
<mujoco model="grasp">
  <include file="baxter.xml"/>

  <default>
    <default class="object">
      <geom friction="0.8 0.01 0.001" condim="4" solref="0.005 1"/>
    </default>
    <default class="mug">
      <geom friction="0.8 0.01 0.001" condim="4" solref="0.005 1" mass="0.015"
            rgba="0.25 0.45 0.8 1"/>
    </default>
  </default>

  <worldbody>
    <geom name="table" type="box" pos="0.72 -0.46 0.38" size="0.30 0.35 0.38"
          rgba="0.55 0.42 0.3 1" friction="0.8 0.01 0.001"/>

    <body name="cuboid" pos="0.72 -0.46 0.81">
      <freejoint name="cuboid"/>
      <geom name="cuboid" class="object" type="box" size="0.025 0.025 0.05" mass="0.2"
            rgba="0.9 0.55 0.1 1"/>
    </body>

    <!-- the mug's frame is at the centre of its bottom face -->
    <body name="mug" pos="0.95 -0.20 0.76">
      <freejoint name="mug"/>
      <geom name="mug_bottom" class="mug" type="cylinder" size="0.035 0.004" pos="0 0 0.004"
            mass="0.05"/>
      <geom name="mug_wall_00" class="mug" type="box" size="0.0025 0.0095 0.045" pos="0.0325 0.0000 0.05" euler="0 0 0.0000"/>
      <geom name="mug_wall_01" class="mug" type="box" size="0.0025 0.0095 0.045" pos="0.0281 0.0162 0.05" euler="0 0 0.5236"/>
      <geom name="mug_wall_02" class="mug" type="box" size="0.0025 0.0095 0.045" pos="0.0163 0.0281 0.05" euler="0 0 1.0472"/>
      <geom name="mug_wall_03" class="mug" type="box" size="0.0025 0.0095 0.045" pos="0.0000 0.0325 0.05" euler="0 0 1.5708"/>
      <geom name="mug_wall_04" class="mug" type="box" size="0.0025 0.0095 0.045" pos="-0.0162 0.0281 0.05" euler="0 0 2.0944"/>
      <geom name="mug_wall_05" class="mug" type="box" size="0.0025 0.0095 0.045" pos="-0.0281 0.0162 0.05" euler="0 0 2.6180"/>
      <geom name="mug_wall_06" class="mug" type="box" size="0.0025 0.0095 0.045" pos="-0.0325 0.0000 0.05" euler="0 0 3.1416"/>
      <geom name="mug_wall_07" class="mug" type="box" size="0.0025 0.0095 0.045" pos="-0.0281 -0.0162 0.05" euler="0 0 3.6652"/>
      <geom name="mug_wall_08" class="mug" type="box" size="0.0025 0.0095 0.045" pos="-0.0163 -0.0281 0.05" euler="0 0 4.1888"/>
      <geom name="mug_wall_09" class="mug" type="box" size="0.0025 0.0095 0.045" pos="-0.0000 -0.0325 0.05" euler="0 0 4.7124"/>
      <geom name="mug_wall_10" class="mug" type="box" size="0.0025 0.0095 0.045" pos="0.0163 -0.0281 0.05" euler="0 0 5.2360"/>
      <geom name="mug_wall_11" class="mug" type="box" size="0.0025 0.0095 0.045" pos="0.0281 -0.0163 0.05" euler="0 0 5.7596"/>
      <geom name="mug_handle_top" class="mug" type="capsule" fromto="0.035 0 0.08 0.06 0 0.08"
            size="0.005" mass="0.007"/>
      <geom name="mug_handle_side" class="mug" type="capsule"
            fromto="0.06 0 0.08 0.06 0 0.03" size="0.005" mass="0.007"/>
      <geom name="mug_handle_bottom" class="mug" type="capsule"
            fromto="0.06 0 0.03 0.035 0 0.03" size="0.005" mass="0.006"/>
    </body>
  </worldbody>
</mujoco>
