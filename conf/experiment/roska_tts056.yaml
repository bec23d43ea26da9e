# @package _global_
# Table 3's ROSKA(0.56) at scale=paper (the row is conf/method/roska_tts056.yaml).
# Use: python -m roska.main +experiment=roska_tts056  (same as method=roska_tts056 scale=paper)
defaults:
  - override /method: roska_tts056
  - override /scale: paper
