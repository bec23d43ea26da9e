# rl_games' AllegroHandPPO.yaml (IsaacGymEnvs at Eureka's time: lr 5e-4, kl 0.016; later
# IsaacGymEnvs raised them to 5e-3 and 0.02), scaled to roska's CPU epoch; see ant.yaml for the
# keys that are the same for every task and for why horizon and the reward path differ.
defaults:
  - default
  - _self_

shared_trunk: true
actor_hidden: [512, 256, 128]
critic_hidden: [512, 256, 128]
horizon: 32                      # horizon_length 8 (IsaacGymEnvs runs the hands on 16384 envs)
num_minibatches: 4               # minibatch_size 32768 of 8 x 16384 = 131072 frames
ppo_epochs: 5
lr: 5.0e-4
kl_threshold: 0.016
critic_coeff: 2.0                # critic_coef 4 (x 0.5)
clip_value: true
bounds_loss_coef: 1.0e-4
normalize_value: true
max_grad_norm: 1.0
reward_scale: 0.01
normalize_reward: true
