# @package _global_
# Table 3's ROSKA(0.74): first round 200 x 6 + 2800 = 4000 epochs; later rounds
# 4 x (6 x 200 x 12 + 1300) = 62800; TTS 66800 = 0.74 of Eureka's 90000.
# Use: python -m roska.main +experiment=roska_tts074
defaults:
  - override /method: roska
  - override /scale: paper
method:
  bo_evaluations: 12
scale:
  epochs_init: 200
  epochs_best_first: 2800
  epochs_bo: 200
  epochs_post: 0
  epochs_best: 1300
