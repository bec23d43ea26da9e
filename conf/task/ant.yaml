# Table 4: Ant (IsaacGym obs 60, act 8) -> here obs 60, act 8 (Gymnasium's ant.xml)
name: ant
description: To make the ant run forward as fast as possible
kwargs:
  frame_skip: 5
  max_episode_steps: 1000
