defaults:
  - override /ppo@_global_.ppo: allegro_hand  # the task's rl_games PPO settings (conf/ppo/allegro_hand.yaml)

# Table 4: AllegroHand (IsaacGym obs 88, act 16) -> here obs 88, act 16 (IsaacGym's full_state
# layout on roska's own 16-DoF Allegro-like hand, envs_assets/allegro_hand.xml)
name: allegro_hand
description: To make the hand spin the object to a target orientation
kwargs:
  frame_skip: 16  # 16 x 2 ms = 32 ms per step, about IsaacGym's 30 Hz control
  max_episode_steps: 600
  success_tolerance: 0.1
