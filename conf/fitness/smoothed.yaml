# The highest trailing mean of `window` epochs' task scores over a candidate's last training
# phase: one spike cannot win a batch (standard error: sigma / sqrt(window)).
name: smoothed
window: 10
