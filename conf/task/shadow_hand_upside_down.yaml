defaults:
  - override /ppo@_global_.ppo: shadow_hand_upside_down  # the task's rl_games PPO settings (conf/ppo/shadow_hand_upside_down.yaml)

# Table 4: ShadowHand-U (IsaacGym obs 211, act 20) -> here obs 211, act 20 (the shadow_hand model
# turned palm down with MjSpec; the cube starts in a settled grasp)
name: shadow_hand_upside_down
description: To make the shadow hand, whose palm faces down, spin the object to a target orientation
kwargs:
  frame_skip: 8
  max_episode_steps: 600
  success_tolerance: 0.1
