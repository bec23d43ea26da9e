# Eureka: N rounds of K rewards, every candidate trained from scratch for T_eureka; the batch's
# best reward is fed back; the output is the best policy over all batches.
name: eureka
description: Eureka (every reward trained from scratch)
rewards: designer
first: eureka
evolve: false
search: none
post: none
extend_first: none
extend: none
feedback: winner
dynamic_population: false
