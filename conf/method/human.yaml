# Baseline: one policy trained on the task's human-designed reward for scale.epochs_eureka epochs
name: human
