# Baseline: one policy trained on the task score (the sparse fitness F) for T_eureka epochs
name: sparse
description: PPO on the task score (the sparse fitness F)
rewards: sparse
revise: false
rounds: 1
samples: 1
first: eureka
evolve: false
search: none
post: none
extend_first: none
extend: none
feedback: best
dynamic_population: false
