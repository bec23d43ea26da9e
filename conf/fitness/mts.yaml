# The paper's fitness (MTS): the highest per-epoch mean task score of a candidate's last
# training phase. Its standard error is one epoch's noise (sigma from the epoch-to-epoch
# differences); the maximum of many noisy epochs is biased upward the longer the phase.
name: mts
