# roska's original PPO settings, the same for every task (python -m roska.main ppo=default):
# separate actor and critic, none of rl_games' value clipping, bounds loss or value
# normalisation. Each task's defaults select conf/ppo/<task>.yaml, its rl_games settings.
horizon: 32
ppo_epochs: 5
minibatch_size: 512
lr: 3.0e-4
lr_schedule: adaptive
kl_threshold: 0.008
gamma: 0.99
lmbda: 0.95
clip_epsilon: 0.2
entropy_coeff: 0.0
critic_coeff: 1.0
max_grad_norm: 1.0
actor_hidden: [256, 128, 64]
critic_hidden: [256, 128, 64]
activation: elu
init_log_std: 0.0
obs_norm: true
normalize_reward: true
# rl_games' options, off here (see the task files and roska.config.PPOConfig)
num_minibatches: 0  # 0: minibatches of minibatch_size frames
reward_scale: 1.0
shared_trunk: false
clip_value: false
bounds_loss_coef: 0.0
normalize_value: false
# torch threads for the PPO update (0: torch's default, all cores). Collection always runs torch
# on one thread while mujoco.batch steps on mujoco_threads. 2 makes the update ~1.3x faster on an
# idle 2-core machine, but when another process holds a core, OpenMP's spinning threads can make
# it 10-50x slower: 1 is the safe default.
update_threads: 1
# float32 | bfloat16: the update's matrix products (forward and backward) in bfloat16 under
# torch.autocast; parameters, Adam, the loss, GAE and collection stay float32. On a CPU with
# bfloat16 instructions (AVX512_BF16 or AMX) the update takes 0.5-0.85 of float32's time (the
# wide networks gain most; docs/performance.md); on others it is slower (roska warns). Other
# numbers: a seed does not reproduce across precisions.
update_precision: float32
