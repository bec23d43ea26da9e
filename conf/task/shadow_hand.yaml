defaults:
  - override /ppo@_global_.ppo: shadow_hand  # the task's rl_games PPO settings (conf/ppo/shadow_hand.yaml)

# Table 4: ShadowHand (IsaacGym obs 211, act 20) -> here obs 211, act 20 (IsaacGym's full_state
# layout on gymnasium-robotics' Shadow hand: 24 joints, 20 actuators, 5 fingertips)
name: shadow_hand
description: To make the shadow hand spin the object to a target orientation
kwargs:
  frame_skip: 8  # 8 x 2 ms = 16 ms per step, about IsaacGym's 1/60 s
  max_episode_steps: 600
  success_tolerance: 0.1
