# ROSKA-100% (Table 2) as a row of its own, so that a study's sweep can list it beside other
# rows without setting method.alpha for all of them; its runs are roska_fixed, alpha 1 (run
# directories <task>_roska_fixed_alpha1_seed<seed>, like method=roska_fixed method.alpha=1).
defaults:
  - roska_fixed
  - _self_
alpha: 1.0
