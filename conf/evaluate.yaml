# quadcurr evaluate: fly a scenario with a controller and score it (docs/specification.md §3).
defaults:
  - optional vehicle: null  # null: the policy's own vehicle (a policy file naming none: cf2x); a PID: cf21
  - sim: default
  - scenario: robust
  - dynamics: nominal        # a fixed or sampled model mismatch for every scenario
  - controller: ppo
  - _self_

policy: null          # policy.npz, a stage checkpoint .zip or a train run dir; null: the shipped one
trials: null          # null: the scenario's own default (robust: 30, split over A, B, C)
seed: 0
backend: pybullet     # pybullet (the reference) | vector
workers: 2            # PyBullet flights run in this many processes
progress: true
mlflow:
  tracking_uri: null
  experiment: quadcurr
  enabled: true

hydra:
  job:
    chdir: false
  run:
    dir: runs/evaluate/${now:%Y-%m-%d_%H-%M-%S-%f}_${scenario.name}_${controller.name}
  sweep:
    dir: runs/evaluate_sweeps/${now:%Y-%m-%d_%H-%M-%S-%f}
    subdir: ${hydra.job.num}_${scenario.name}_${controller.name}
