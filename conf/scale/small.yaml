# Minutes on a 2-core laptop: one roska or eureka run on ant takes about half an hour.
# One epoch = 32 envs x ppo.horizon (32) = 1024 frames. The paper's ratios between phases are
# kept (T_eureka 3000 : T_init 500 : T_best 2500 : T_BO 200 : T_post 300 : T_U 500 = 150 : 25 :
# 125 : 10 : 15 : 25), so TTS comes out as at scale=paper: eureka 4500 epochs, roska 4015 (0.89).
name: small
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
