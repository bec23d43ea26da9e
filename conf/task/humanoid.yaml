# Table 4: Humanoid (IsaacGym obs 108, act 21) -> here obs 92, act 17 (Gymnasium's humanoid.xml
# has 17 actuated joints, IsaacGym's 21)
name: humanoid
description: To make the humanoid run as fast as possible
kwargs:
  frame_skip: 5
  max_episode_steps: 1000
