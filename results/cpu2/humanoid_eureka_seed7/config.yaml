task:
  name: humanoid
  description: To make the humanoid run as fast as possible
  kwargs:
    model: isaac
    frame_skip: null
    max_episode_steps: 1000
  module: ''
method:
  name: eureka
  description: Eureka (every reward trained from scratch)
  rewards: designer
  revise: true
  rounds: null
  samples: null
  first: eureka
  evolve: false
  search: none
  search_epochs: bo
  post: none
  extend_first: none
  extend: none
  feedback: winner
  dynamic_population: false
  initial_points:
  - 0.0
  - 0.2
  - 0.4
  - 0.6
  - 0.8
  - 1.0
  bo_evaluations: 12
  uniform_points: 11
  alpha: 0.5
  score_window: 0
  epochs: ''
  compare: roska
llm:
  provider: offline
  model: offline
  temperature: 1.0
  timeout_s: 120.0
  max_retries: 4
  api_key_env: null
  api_base: null
  cache_dir: null
  cache: true
  replay: false
  max_tokens: null
  drift: 0.3
  path: ''
  price:
    prompt_per_1m: null
    completion_per_1m: null
ppo:
  horizon: 32
  ppo_epochs: 5
  minibatch_size: 512
  num_minibatches: 4
  lr: 0.0005
  lr_schedule: adaptive
  kl_threshold: 0.008
  min_lr: 1.0e-06
  max_lr: 0.01
  gamma: 0.99
  lmbda: 0.95
  clip_epsilon: 0.2
  entropy_coeff: 0.0
  critic_coeff: 2.0
  max_grad_norm: 1.0
  actor_hidden:
  - 400
  - 200
  - 100
  critic_hidden:
  - 400
  - 200
  - 100
  activation: elu
  init_log_std: 0.0
  obs_norm: true
  normalize_reward: true
  reward_scale: 0.01
  shared_trunk: true
  clip_value: true
  bounds_loss_coef: 0.0001
  normalize_value: true
  update_threads: 1
scale:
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
executor:
  kind: isolated
  workers: 2
  address: null
  memory_gb: 0.0
  stall_timeout_s: 120.0
  stall_factor: 20.0
  checkpoint_s: 300.0
reward:
  max_step_ms: 50.0
eval:
  episodes: null
  num_envs: 64
  bootstrap: 2000
  retrain_seeds: 0
fitness:
  name: smoothed
  window: 10
  every: 10
  episodes: 16
  margin_se: 0.0
policy:
  keep: best
seed: 7
resume: null
results_dir: /work/main/results/cpu2
logger: csv
progress: false
mujoco_threads: 1
torch_threads: 1
design:
  ant_eureka: 8
  ant_roska: 8
  humanoid_eureka: 8
  humanoid_roska: 8
  ant_roska_frozen: 5
  ant_roska_fixed_alpha1: 5
  ant_sparse: 5
  ant_human: 5
  ant_sparse_tts: 5
  ant_human_tts: 5
  humanoid_roska_frozen: 5
  humanoid_roska_fixed_alpha1: 5
  humanoid_sparse: 5
  humanoid_human: 5
  humanoid_sparse_tts: 5
  humanoid_human_tts: 5
  ant_roska_tinit_eureka: 3
  ant_roska_bo4x: 3
