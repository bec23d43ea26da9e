# The paper's epoch counts (Appendix, "Calculation of TTS"). IsaacGym's epochs are 4096 envs x 16
# steps; here an epoch is num_envs x ppo.horizon frames on the CPU.
name: paper
num_envs: 64
epochs_eureka: 3000
epochs_init: 500
epochs_best: 2500
epochs_best_first: 0
epochs_bo: 200
epochs_post: 300
epochs_uniform: 500
rounds: 5
samples: 6
eval_episodes: 64
