# Baseline with ROSKA's whole budget: one policy on the human-designed reward for ROSKA's
# entire planned TTS at the same scale (metrics.planned_tts of the roska row, method.compare;
# scale=paper: 80300)
defaults:
  - human
  - _self_
name: human_tts
description: PPO on the human-designed reward, for ROSKA's whole TTS as one policy
epochs: tts
