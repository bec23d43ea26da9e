# The CPU study's ant budget (python -m roska.main -m +study=cpu picks cpu_<task>). Chosen from
# the human reward's learning curve on this 2-core machine (results/budget/, README "The CPU
# study"): its 50-epoch mean task score is 0.62 at 150 epochs, 1.11 at 300, 2.00 at 650, ~2.5 from
# 850 and 2.63 at 1200. T_eureka = 300 is where it reaches ~45 % of its 1200-epoch level (the
# same fraction as humanoid's budget): the plateau (~850) would make the grid ~3x longer than
# this machine can run. The paper's ratios between phases are kept (150 : 25 : 125 : 10 : 15 :
# 25 of T_eureka = 300 : 50 : 250 : 20 : 30 : 50), so the TTS ratios stay Eureka 1, ROSKA 0.89,
# ROSKA(0.56) 0.56. One epoch = 32 envs x ppo.horizon (32) = 1024 frames.
name: cpu
num_envs: 32
epochs_eureka: 300
epochs_init: 50
epochs_best: 250
epochs_best_first: 0
epochs_bo: 20
epochs_post: 30
epochs_uniform: 50
rounds: 5
samples: 6
eval_episodes: 64
