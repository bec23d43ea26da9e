# Table 3's ROSKA(0.56) as a row: at scale=paper, first round 200 x 6 + 2800 = 4000 epochs;
# later rounds 4 x (6 x 200 x 9 + 800) = 46400; TTS 50400 = 0.56 of Eureka's 90000.
defaults:
  - roska
  - _self_
name: roska_tts056
description: ROSKA at 0.56 of Eureka's TTS (Table 3)
first: init*0.4
post: none
extend_first: best*1.12
extend: best*0.32
bo_evaluations: 9
initial_points: [0.0, 0.25, 0.5, 0.75, 1.0]
