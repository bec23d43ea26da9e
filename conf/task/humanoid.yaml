defaults:
  - override /ppo@_global_.ppo: humanoid  # the task's rl_games PPO settings (conf/ppo/humanoid.yaml)

# Table 4: Humanoid (IsaacGym obs 108, act 21) -> here obs 108, act 21 (model isaac, default:
# roska's IsaacGym-like envs_assets/isaac_humanoid.xml, 3 x 0.00555 s = ~1/60 s per env step);
# model gymnasium: Gymnasium's humanoid.xml (no ankles: obs 92, act 17; 5 x 0.003 s).
name: humanoid
description: To make the humanoid run as fast as possible
kwargs:
  model: isaac
  frame_skip: null  # null: the robot's own (isaac 3, gymnasium 5 physics steps per env step)
  max_episode_steps: 1000
