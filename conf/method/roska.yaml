# ROSKA: reward-policy co-evolution with SC-BO policy evolution (paper: J=12, T_BO=200)
name: roska
search: scbo
initial_points: [0.0, 0.2, 0.4, 0.6, 0.8, 1.0]
bo_evaluations: 12
