defaults:
  - override /ppo@_global_.ppo: franka_cabinet  # the task's rl_games PPO settings (conf/ppo/franka_cabinet.yaml)

# Table 4: FrankaCabinet (IsaacGym obs 23, act 9) -> here obs 23, act 9 (gymnasium-robotics'
# Franka, 7 arm joints + 2 fingers, in front of roska's own cabinet, envs_assets/cabinet.xml)
name: franka_cabinet
description: To open the cabinet door
kwargs:
  frame_skip: 8  # 8 x 2 ms = 16 ms per step, about IsaacGym's 1/60 s
  max_episode_steps: 500
