# rl_games' AntPPO.yaml (IsaacGymEnvs), scaled to roska's CPU epoch. Unlisted keys come from
# default.yaml and equal rl_games' (gamma 0.99, tau/lmbda 0.95, e_clip 0.2, entropy 0, elu,
# sigma_init 0, normalize_input). How each value maps onto rl_games' and why some differ:
defaults:
  - default
  - _self_

shared_trunk: true               # network.separate: False, one trunk for mean and value
actor_hidden: [256, 128, 64]     # mlp.units
critic_hidden: [256, 128, 64]    # = actor_hidden (the shared trunk)
# horizon_length 16 with 4096 envs = 65536 frames per epoch. With scale.num_envs 16-64 that
# would be 256-1024 frames; every task keeps roska's CPU epoch of num_envs x 32 frames instead
# (the scale tables, budgets and TTS frames are counted in it).
horizon: 32
num_minibatches: 2               # minibatch_size 32768 of 65536 frames: 2 per mini-epoch
ppo_epochs: 4                    # mini_epochs
lr: 3.0e-4                       # learning_rate, adaptive schedule
kl_threshold: 0.008
critic_coeff: 1.0                # critic_coef 2: rl_games' critic loss is 0.5 x coef x error^2
clip_value: true
bounds_loss_coef: 1.0e-4
normalize_value: true
max_grad_norm: .inf              # truncate_grads: False (no gradient clipping)
# reward_shaper.scale_value 0.01, then roska's return normaliser (normalize_reward, not in
# rl_games): it is scale-equivariant, so the 0.01 cancels while it is on; it re-estimates each
# new reward's scale (LLM rewards differ by orders of magnitude, and a fused start keeps
# theta_best's value statistics under a new reward). normalize_reward=false: rl_games' exact
# reward path.
reward_scale: 0.01
normalize_reward: true
