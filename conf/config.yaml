# roska: python -m roska.main task=<name> method=<name> scale=<smoke|small|paper> seed=<int>
defaults:
  - roska_schema
  - ppo: default  # listed before task: a task's defaults select its own option (conf/ppo/)
  - task: ant
  - method: roska
  - llm: offline
  - scale: small
  - _self_

seed: 0
# csv | tensorboard | both | none (torchrl loggers, written under the run directory)
logger: csv
progress: true
# threads of mujoco.batch while collecting (torch uses one then; ppo.update_threads while updating)
mujoco_threads: 2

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
