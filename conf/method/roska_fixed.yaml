# ROSKA with a fixed fusion ratio (Table 2: method.alpha=0, 0.5, 1 -> ROSKA-0%/50%/100%)
name: roska_fixed
search: fixed
alpha: 0.5
