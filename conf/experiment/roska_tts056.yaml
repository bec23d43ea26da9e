# @package _global_
# Table 3's ROSKA(0.56): first round 200 x 6 + 2800 = 4000 epochs; later rounds
# 4 x (6 x 200 x 9 + 800) = 46400; TTS 50400 = 0.56 of Eureka's 90000.
# Use: python -m roska.main +experiment=roska_tts056
defaults:
  - override /method: roska
  - override /scale: paper
method:
  bo_evaluations: 9
  initial_points: [0.0, 0.25, 0.5, 0.75, 1.0]
scale:
  epochs_init: 200
  epochs_best_first: 2800
  epochs_bo: 200
  epochs_post: 0
  epochs_best: 800
