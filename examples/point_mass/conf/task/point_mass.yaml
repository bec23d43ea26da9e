# Your own task's config: conf/task/point_mass.yaml on Hydra's search path
# (python -m roska.main hydra.searchpath=[file://$PWD/examples/point_mass/conf] task=point_mass).
# PPO: conf/ppo/default.yaml (a task may pick its own: defaults: [override /ppo@_global_.ppo: X])
name: point_mass
# the module that registers the task (roska.envs.register_task): imported by roska.main and by
# every training worker; a dotted name importable from the current directory, or a .py path
module: examples.point_mass.task
description: To move the point mass to the red target and stay there
kwargs:
  frame_skip: 2
  max_episode_steps: 200
