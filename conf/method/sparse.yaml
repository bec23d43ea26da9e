# Baseline: one policy trained on the task score (the sparse fitness F) for scale.epochs_eureka epochs
name: sparse
