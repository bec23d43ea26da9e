# roska: python -m roska.main task=<name> method=<name> scale=<smoke|small|paper> seed=<int>
defaults:
  - roska_schema
  - ppo: default  # listed before task: a task's defaults select its own option (conf/ppo/)
  - task: ant
  - method: roska
  - llm: offline
  - scale: smoke  # ~25 s here; scale=small (~30 min) is the first real experiment
  - fitness: smoothed  # the one number every decision uses: mts | smoothed | validation
  - _self_

seed: 0
# the state a candidate keeps, fuses, evaluates and exports: best (the one its fitness
# scored, as rl_games' best checkpoint) | last (the end of its training)
policy:
  keep: best
# csv | tensorboard | both | wandb | none (torchrl loggers, written under the run directory;
# wandb needs the wandb extra, and logs the jobs' scalars to CSV)
logger: csv
progress: true
# threads of mujoco.batch while collecting (torch uses one then; ppo.update_threads while updating)
mujoco_threads: 2
# torch's intra-op threads in every process of the run, set at start-up whatever the launcher's
# OMP_NUM_THREADS: the same seed gives the same numbers under the basic, joblib and submitit
# launchers
torch_threads: 1

# a default directory is never another run's: the time to the second, then 6 random hex digits
# (roska_unique, registered by roska.main; one value per process, shared by a sweep's jobs)
hydra:
  run:
    dir: outputs/${task.name}/${method.name}/${now:%Y-%m-%d_%H-%M-%S}_seed${seed}_${roska_unique:}
  sweep:
    dir: multirun/${now:%Y-%m-%d_%H-%M-%S}_${roska_unique:}
    subdir: ${task.name}_${method.name}_${scale.name}_seed${seed}_${hydra.job.num}
  job:
    chdir: false
