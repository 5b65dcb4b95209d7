"""Inverse reinforcement learning from successful and failed grasps ([XLZ19], math.md §9).

- :mod:`.demos` -- grasp demonstrations (9-D states, 4-D actions, labels) from bags or rollouts;
- :mod:`.ground_truth` -- the evaluation reward of [XLZ19] Eq. 15 on convex hulls;
- :mod:`.metrics` -- AVD and the MSE of relative reward differences;
- :mod:`.agent` -- the feature, mapping, actor and critic modules trained DDPG-style (PyTorch);
- :mod:`.halfspace` -- normal-vector sets, greedy set similarity, the potential dU (Eqs. 7-13);
- :mod:`.birlf` -- PolicyWalk over the reward weights: BIRLF (Eq. 6), BIRLF-A (Eq. 14), BIRL;
- :mod:`.maxent`, :mod:`.ssirl`, :mod:`.gpirl` -- the baselines on fixed features
  (:mod:`.features`);
- :mod:`.yardsticks` -- two reference rows: behaviour cloning alone, DDPG on Eq. 15 itself;
- :mod:`.training` -- the loop every method shares: rollouts in the sim, DDPG under the
  method's reward, the method's reward step, the metrics along the way.

ROS-free; torch only here.
"""
