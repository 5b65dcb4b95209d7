#!/usr/bin/env python3
"""How tight a hole MuJoCo simulates stably here: the peg-in-hole at several radial clearances.

    python ros2_ws/src/lff_sim_bridge/tools/peg_clearance.py          # about 1 min

For each clearance, two scripted insertions through the Cartesian servo (100 Hz):

- aligned: the tip over the hole's axis, straight down at 10 mm/s;
- slide-in: the tip pressed onto the block 6 mm before the hole (the flange 1 or 3 mm below the
  tip's contact height), slid towards the hole with a sideways correction of the tip's x error
  (gain 2 /s) until the tip is within 0.5 mm of the axis, then pushed down: the primitive of
  [HDM20] Sect. IV-A with a robot that cannot tilt its peg on purpose.

It prints the verdict, the tip's final error, the deepest contact penetration MuJoCo allowed
(its contacts are soft: the penetration under load is the resolution of the fit) and whether
the peg ever went further from the axis inside the hole than the clearance plus that.
"""
from __future__ import annotations

import numpy as np

from lff_sim_bridge.kinematics import ArmKinematics, ResolvedRate
from lff_sim_bridge.sim import Simulation
from lff_sim_bridge.tasks.peg_in_hole import (FLANGE_TO_TIP, HOLE_AXIS, HOLE_TOP, PEG_RADIUS,
                                              PegInHole)

CLEARANCES = (5e-4, 2e-4, 1e-4, 5e-5, 2e-5, 1e-5)
KIN = ArmKinematics("ur5", "tool0")


def insert(clearance: float, *, start_dy: float, press: float | None) -> tuple:
    """One scripted insertion; (outcome, error [m], max penetration [m], max radial [m])."""
    task = PegInHole(clearance)
    sim = Simulation("ur5", task, control_rate=100.0)
    _, rotation = KIN.pose(sim.joint_state().position)
    height = 0.02 if press is None else 0.001
    q0 = KIN.inverse([HOLE_AXIS[0], HOLE_AXIS[1] + start_dy, HOLE_TOP + height + FLANGE_TO_TIP],
                     rotation, sim.joint_state().position)
    sim.reset(initial_position=q0)
    servo = ResolvedRate.for_arm(KIN, rotation, period=sim.control_period)
    phase = 2 if press is None else 0
    penetration = radial = 0.0
    for step in range(1000):
        q = sim.joint_state().position
        flange, _ = KIN.pose(q)
        tip, _ = sim.tracked_pose()
        ex = HOLE_AXIS[0] - tip[0]
        if phase == 0:
            velocity = [0.0, 0.0, -0.005]
            if flange[2] < HOLE_TOP + FLANGE_TO_TIP - press:
                phase = 1
        elif phase == 1:
            velocity = [2.0 * ex, 0.005, 0.0]
            if tip[1] > HOLE_AXIS[1] - 0.0005 or step > 600:
                phase = 2
        else:
            velocity = [2.0 * ex, 0.0, -0.005 if press is not None else -0.01]
        sim.step(servo.joint_velocity(q, velocity))
        if sim.data.ncon:
            penetration = max(penetration, float(-np.min(sim.data.contact.dist[:sim.data.ncon])))
        if tip[2] < HOLE_TOP - 0.001:
            radial = max(radial, float(np.hypot(*(tip[:2] - HOLE_AXIS))))
        if sim.outcome() is not None:
            break
    return sim.outcome(), task.error(sim.model, sim.data), penetration, radial


def main() -> None:
    print("| radial clearance | aligned | slide-in, press 1 mm | slide-in, press 3 mm | "
          "deepest penetration | beyond the clearance in the hole |")
    print("|---|---|---|---|---|---|")
    for clearance in CLEARANCES:
        cells, deepest, beyond = [], 0.0, 0.0
        for start_dy, press in ((0.0, None), (-0.006, 0.001), (-0.006, 0.003)):
            outcome, error, penetration, radial = insert(clearance, start_dy=start_dy,
                                                         press=press)
            deepest = max(deepest, penetration)
            if radial:
                beyond = max(beyond, radial - PEG_RADIUS - clearance)
            verdict = "inserted" if outcome.success else outcome.failure_mode
            cells.append(f"{verdict} ({', '.join(f'{v * 1e3:+.2f}' for v in error)} mm)")
        print(f"| {clearance * 1e3:.3f} mm | {' | '.join(cells)} | {deepest * 1e6:.0f} um | "
              f"{max(beyond, 0.0) * 1e6:.0f} um |", flush=True)


if __name__ == "__main__":
    main()
