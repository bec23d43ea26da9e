defaults:
  - override /ppo@_global_.ppo: ant  # the task's rl_games PPO settings (conf/ppo/ant.yaml)

# Table 4: Ant (IsaacGym obs 60, act 8) -> here obs 60, act 8 on either robot.
# kwargs.model: isaac (default: roska's IsaacGym-like envs_assets/isaac_ant.xml, gear 15,
# 3 x 0.00555 s = ~1/60 s per env step) | gymnasium (Gymnasium's ant.xml, gear 150, 5 x 0.01 s).
name: ant
description: To make the ant run forward as fast as possible
kwargs:
  model: isaac
  frame_skip: null  # null: the robot's own (isaac 3, gymnasium 5 physics steps per env step)
  max_episode_steps: 1000
