# The CPU study's humanoid budget (python -m roska.main -m +study=cpu picks cpu_<task>). Chosen
# from the human reward's learning curve on this 2-core machine (results/budget/, README "The CPU
# study"): its 50-epoch mean task score is 0.63 at 150 epochs, 0.86 at 300, 1.01 at 600 and
# 1.32 at 1200, still rising. T_eureka = 150 is where it reaches ~45 % of its 1200-epoch level
# (the same fraction as ant's budget); a humanoid epoch costs ~1.4x an ant epoch here. The
# paper's ratios between phases are kept (as scale=small), so the TTS ratios stay Eureka 1,
# ROSKA 0.89, ROSKA(0.56) 0.56. One epoch = 32 envs x ppo.horizon (32) = 1024 frames.
name: cpu
num_envs: 32
epochs_eureka: 150
epochs_init: 25
epochs_best: 125
epochs_best_first: 0
epochs_bo: 10
epochs_post: 15
epochs_uniform: 25
rounds: 5
samples: 6
eval_episodes: 64
