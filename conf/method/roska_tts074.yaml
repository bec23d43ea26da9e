# Table 3's ROSKA(0.74) as a row: at scale=paper, first round 200 x 6 + 2800 = 4000 epochs;
# later rounds 4 x (6 x 200 x 12 + 1300) = 62800; TTS 66800 = 0.74 of Eureka's 90000. The
# budgets are fractions of the scale's (T_init 500 -> 200, T_best 2500 -> 2800 / 1300), so the
# row keeps its shape at every scale.
defaults:
  - roska
  - _self_
name: roska_tts074
description: ROSKA at 0.74 of Eureka's TTS (Table 3)
first: init*0.4
post: none
extend_first: best*1.12
extend: best*0.52
bo_evaluations: 12
