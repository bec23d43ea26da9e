# Seconds: for CI and for checking a setup. One epoch = 16 envs x ppo.horizon (32) = 512 frames.
name: smoke
num_envs: 16
epochs_eureka: 4
epochs_init: 2
epochs_best: 2
epochs_best_first: 0
epochs_bo: 1
epochs_post: 1
epochs_uniform: 2
rounds: 2
samples: 2
eval_episodes: 8
