# @package _global_
# Table 3's ROSKA(0.74) at scale=paper (the row is conf/method/roska_tts074.yaml).
# Use: python -m roska.main +experiment=roska_tts074  (same as method=roska_tts074 scale=paper)
defaults:
  - override /method: roska_tts074
  - override /scale: paper
