# Baseline with ROSKA's sequential budget: one policy on the task score for as many epochs as
# ROSKA's final policy trains in sequence at the same scale (metrics.sequential_epochs of the
# roska row, method.compare; scale=paper: 500 + 2500 + 4 x (200 + 300 + 2500) = 15000)
defaults:
  - sparse
  - _self_
name: sparse_seq
description: PPO on the task score, as long as ROSKA's final policy trains in sequence
epochs: sequential
