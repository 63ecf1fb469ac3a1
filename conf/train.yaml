# quadcurr train: a curriculum of PPO stages. `quadcurr train --cfg job` prints the result.
defaults:
  - vehicle: cf2x
  - sim: default
  - task: tuned             # the paper's task with training's departures; task=paper: the paper's own
  - ppo: tuned
  - dynamics: nominal       # the model mismatch every episode draws (a stage may override it)
  - curriculum: three_stage
  - scenario@evaluation.scenario: robust
  - _self_
  - budget: default         # after _self_: a budget may override anything here
  - optional hparams_search: null  # an Optuna search (conf/hparams_search/), with -m
  - optional experiment: null      # a whole-run preset (conf/experiment/): paper, table2, crazyflie, smoke

seed: 0
resume: null              # a train run directory: continue it where it stopped
init_from: null           # an SB3 checkpoint (.zip) the first stage starts from, e.g. to fine-tune
progress: true            # a progress bar per stage
evaluation:              # the finished curriculum's policy is flown through a scenario
  enabled: true           # its trials: evaluation.scenario.trials (robust: 30)
  backend: pybullet
  workers: 2
mlflow:
  tracking_uri: null      # null: sqlite:///mlflow.db here, what a bare `mlflow ui` shows
  experiment: quadcurr
  enabled: true
objective:                # what the job returns to a sweeper (Optuna tunes on it)
  metric: samples_to_spec # samples_to_spec (minimize; never met: +inf) | final_success (maximize)
  seeds: null             # a list: train once per seed, return their aggregate (one trial, several seeds)
  aggregate: median       # median | worst (the most samples, the lowest success): every seed must hold

# The task's departures from the paper are task=tuned (conf/task/tuned.yaml); this one is PPO's,
# for the tuned task's ±20 % action range.
ppo:
  log_std_init: -1.4      # exploration noise e^-1.4 · 20 % ≈ 5 % RPM

hydra:
  job:
    chdir: false
  run:
    dir: runs/train/${now:%Y-%m-%d_%H-%M-%S-%f}_${curriculum.name}_seed${seed}
  sweep:
    dir: runs/sweeps/${now:%Y-%m-%d_%H-%M-%S-%f}
    subdir: ${hydra.job.num}_${curriculum.name}_seed${seed}
