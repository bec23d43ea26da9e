# Probe (results/cpu2/PREREGISTRATION.md): ROSKA whose SC-BO evaluations each train 4 x T_BO
# (s(alpha) averages a quarter of that, as ROSKA's does of T_BO). Does the chosen alpha fall
# toward the official runs' 0.34-0.8 when a fresh init has time to learn?
defaults:
  - roska
  - _self_
name: roska_bo4x
description: ROSKA with alpha evaluations 4x longer (probe)
search_epochs: bo*4
