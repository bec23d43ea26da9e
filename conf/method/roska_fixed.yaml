# ROSKA with a fixed fusion ratio (Table 2: method.alpha=0, 0.5, 1 -> ROSKA-0%/50%/100%)
defaults:
  - roska
  - _self_
name: roska_fixed
description: ROSKA with a fixed fusion ratio
search: fixed
alpha: 0.5
