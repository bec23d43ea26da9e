# ROSKA (Algorithm 1): batch 0 from scratch for T_init, its winner trained T_best_first more;
# later candidates evolve from theta_best by SC-BO over alpha (J evaluations of T_BO, paper:
# J=12, T_BO=200), then T_post; a batch's winner trains T_best more and replaces theta_best
# only if it beats it (otherwise the dynamic population asks again).
name: roska
description: ROSKA (reward-policy co-evolution, SC-BO fusion)
rewards: designer
first: init
evolve: true
search: scbo
search_epochs: bo
post: post
extend_first: best_first
extend: best
feedback: best
dynamic_population: true
initial_points: [0.0, 0.2, 0.4, 0.6, 0.8, 1.0]
bo_evaluations: 12
