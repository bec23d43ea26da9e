# Baseline: one policy trained on the task's human-designed reward for T_eureka epochs
name: human
description: PPO on the human-designed reward
rewards: human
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
