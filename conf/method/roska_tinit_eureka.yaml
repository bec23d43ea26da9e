# Probe (results/cpu2/PREREGISTRATION.md): ROSKA whose batch-0 candidates train for T_eureka
# from scratch, as Eureka's do, instead of T_init: the batch-0 reward is picked after as long
# a training as Eureka's pick. Does the short batch-0 selection cause ROSKA's ant stall?
defaults:
  - roska
  - _self_
name: roska_tinit_eureka
description: ROSKA with batch 0 trained for T_eureka (probe)
first: eureka
