<!--
Mini-golf ([GB12] Sect. 7, Fig. 9): a 4 x 2 m green (x 0..4 m, y -1..1 m, its level 0.15 m above
the floor), a golf ball and a hole at (2.8, 0.15) m, putted by the putter robot (putter.xml),
which the task sets down at the ball (lff_sim_bridge/tasks/golf.py documents the task).

The green is the height field "green" (401 x 201 points, 1 cm apart); its heights are written by
the task from the green's function (lff_sim_bridge/tasks/greens.py: wavy or arctan), so this one
file serves every golf task. The hfield geom is centred on the green; its elevation spans
FIELD_RANGE = 0.24 m from FIELD_BOTTOM = 0.12 m below the green's level (geom z = 0.03).
The ball: 42.67 mm, 45.9 g (the rules' limits), condim 3 (rolling friction from MuJoCo's
contacts on a height field turns a rolling ball aside by the grid's triangles; the green's
rolling resistance is a force the task applies instead). The head-ball contact is a pair with
a stiffer, critically damped reference (timeconst 12 ms: a crisp strike without a hop) and low
friction (the face imparts no spin).
-->
<mujoco model="golf">
  <include file="putter.xml"/>

  <asset>
    <hfield name="green" nrow="201" ncol="401" size="2 1 0.24 0.03"/>
    <texture name="turf" type="2d" builtin="checker" rgb1="0.32 0.62 0.3" rgb2="0.3 0.58 0.28"
             width="64" height="64"/>
    <material name="turf" texture="turf" texrepeat="40 20"/>
  </asset>

  <worldbody>
    <geom name="green" type="hfield" hfield="green" pos="2 0 0.03" material="turf"
          friction="0.6 0.005 0.0001" contype="1" conaffinity="1"/>
    <geom name="flag_pole" type="cylinder" size="0.006 0.4" pos="2.8 0.15 0.45"
          rgba="0.95 0.95 0.95 1"/>
    <geom name="flag" type="box" size="0.08 0.002 0.05" pos="2.886 0.15 0.8"
          rgba="0.9 0.15 0.1 1"/>
    <body name="ball" pos="0.8 0 0.17135">
      <freejoint name="ball"/>
      <geom name="ball" type="sphere" size="0.02135" mass="0.0459" condim="3"
            friction="0.6 0.005 0.0001" contype="3" conaffinity="3" rgba="0.98 0.98 0.98 1"/>
    </body>
  </worldbody>

  <contact>
    <pair geom1="putter/head" geom2="ball" condim="3" friction="0.05 0.05 0.005 0.0001 0.0001"
          solref="0.012 1"/>
  </contact>
</mujoco>
