# Minutes on a 2-core laptop. One epoch = 64 envs x ppo.horizon (32) = 2048 frames.
name: small
num_envs: 64
epochs_eureka: 300
epochs_init: 50
epochs_best: 250
epochs_bo: 20
epochs_post: 30
epochs_uniform: 50
rounds: 5
samples: 6
eval_steps: 0
