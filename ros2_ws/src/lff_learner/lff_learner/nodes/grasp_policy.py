"""``ros2 run lff_learner grasp_policy``: a learnt grasp policy executing grasps in the sim over DDS.

    ros2 run lff_sim_bridge sim --ros-args -p robot:=baxter -p task:=grasp_cuboid -p rate:=100.0
    ros2 run lff_learner grasp_policy --ros-args -p policy:=policy.pt -p episodes:=5

Node ``grasp_policy``; parameters in config/grasp_policy.yaml (``GRASP_POLICY``). Per episode:
reset the sim (``~/reset``, trial id = the episode's number), then the grasp episode of
:mod:`lff_sim_bridge.grasping` over DDS, lockstep: each command on ``command_topic`` (the
controlled joints' velocities from the policy's 4-D action) is answered by the sim with the next
/joint_states, which the node waits for; the sim's verdict comes on ``outcome_topic``. One line
per episode (steps, how the action phase ended, the verdict); the exit status is 0 when at
least one grasp succeeded, 1 when none did, 2 when it could not run (no policy file, a peer
missing, a state not arriving within ``timeout``, a NaN action: the episode is refused and
nothing is commanded).
"""
from __future__ import annotations

from pathlib import Path

from rclpy.node import Node

from lff_common.ros.calls import PeerError
from lff_common.ros.parameters import declare_parameters
from lff_common.ros.startup import run_once
from lff_learner.config import GRASP_POLICY
from lff_learner.irl.agent import SavedPolicy
from lff_sim_bridge.ros.grasp_client import DdsGraspClient
from lff_sim_bridge.tasks.grasp import grasp_task


class GraspPolicyNode(Node):
    """Parameters, the sim client and the episodes (module docstring)."""

    def __init__(self) -> None:
        super().__init__(GRASP_POLICY.node)
        c = self.config = declare_parameters(self, GRASP_POLICY)
        if not c.policy or not Path(c.policy).is_file():
            raise ValueError(f"parameter policy must name a policy file, got {c.policy!r}")
        self.policy = SavedPolicy(c.policy)
        self.sim = DdsGraspClient(self, grasp_task(c.object), c.rate, sim_node=c.sim_node,
                                  state_topic=c.state_topic, command_topic=c.command_topic,
                                  outcome_topic=c.outcome_topic, timeout=c.timeout)

    def run(self) -> bool:
        """Every episode; True when a grasp succeeded."""
        self.sim.wait_for_peers()
        successes = 0
        for episode in range(1, self.config.episodes + 1):
            first = self.sim.reset(episode)
            try:
                record = self.sim.episode.run(self.policy, first)
            except ValueError as exc:
                raise PeerError(f"episode {episode} refused: {exc}") from None
            outcome = record.outcome
            successes += outcome.success
            verdict = "SUCCESS" if outcome.success else f"failure ({outcome.failure_mode})"
            self.get_logger().info(
                f"episode {episode:2d}  {len(record.actions):3d} steps  ended {record.end:<7} "
                f"{verdict:<22} {outcome.note}")
        self.get_logger().info(f"{successes} of {self.config.episodes} grasps succeeded")
        return successes > 0


def main(args: list[str] | None = None) -> int:
    return run_once(GRASP_POLICY.node, GraspPolicyNode, GraspPolicyNode.run, args)
