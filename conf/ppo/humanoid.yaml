# rl_games' HumanoidPPO.yaml (IsaacGymEnvs), scaled to roska's CPU epoch; see ant.yaml for the
# keys that are the same for every task and for why horizon and the reward path differ.
defaults:
  - default
  - _self_

shared_trunk: true
actor_hidden: [400, 200, 100]
critic_hidden: [400, 200, 100]
horizon: 32                      # horizon_length 32
num_minibatches: 4               # minibatch_size 32768 of 32 x 4096 = 131072 frames
ppo_epochs: 5
lr: 5.0e-4
kl_threshold: 0.008
critic_coeff: 2.0                # critic_coef 4 (x 0.5)
clip_value: true
bounds_loss_coef: 1.0e-4
normalize_value: true
max_grad_norm: 1.0               # truncate_grads: True, grad_norm 1.0
reward_scale: 0.01
normalize_reward: true
