# Control: ROSKA's exact schedule and budget, but no new rewards after batch 0: every later
# candidate evolves theta_best on R_best again. What ROSKA gains over this row is what the
# reward revisions add over longer training of one policy.
defaults:
  - roska
  - _self_
name: roska_frozen
description: ROSKA without reward revisions (control)
revise: false
