# ROSKA-U, as the paper's TTS formula: batch 0 from scratch for T_eureka; later candidates search
# 11 evenly spaced alphas (T_U epochs each), then train T_best each; no winner extension.
defaults:
  - roska
  - _self_
name: roska_u
description: ROSKA-U (uniform search over alpha)
first: eureka
search: uniform
search_epochs: uniform
uniform_points: 11
post: best
extend_first: none
extend: none
