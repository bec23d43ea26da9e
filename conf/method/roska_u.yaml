# ROSKA-U: uniform search over 11 evenly spaced alphas, each trained scale.epochs_uniform epochs
name: roska_u
search: uniform
uniform_points: 11
