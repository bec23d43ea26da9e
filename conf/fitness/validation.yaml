# The deterministic policy's mean task score on `episodes` validation episodes every `every`
# epochs (and after a phase's last epoch), on env seeds no training job and no held-out test
# uses; the best round wins, its state is the one kept. Its env steps are counted
# (validation_frames in the summary), for every method alike.
name: validation
every: 10
episodes: 16
