# Baseline with ROSKA's whole budget: one policy on the task score for ROSKA's entire planned
# TTS at the same scale (metrics.planned_tts of the roska row, method.compare; scale=paper:
# 80300)
defaults:
  - sparse
  - _self_
name: sparse_tts
description: PPO on the task score, for ROSKA's whole TTS as one policy
epochs: tts
