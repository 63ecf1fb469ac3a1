# quadcurr evaluate: fly a scenario with a controller and score it (docs/specification.md §3).
defaults:
  - optional vehicle: null  # null: the policy's own vehicle (a policy file naming none: cf2x); a PID: cf21
  - sim: default
  - scenario: robust
  - dynamics: nominal        # a fixed or sampled model mismatch for every scenario
  - controller: ppo
  - _self_

policy: null          # policy.npz, a stage checkpoint .zip or a train run dir; null or crazyflie: the shipped
                      # real-Crazyflie one (cf21); paper: the paper's reproduction (cf2x)
observers: null       # {} or settings (lift_tau, torque_tau, motor_tau, ...): a motor correction after a learned
                      # policy trained without one (quadcurr/task/observers.py); export takes the same key
sim:
  backend: pybullet   # pybullet (the reference) | vector; the flights' number: scenario.trials
seed: 0
workers: 2            # PyBullet flights run in this many processes
trials: null          # the old name of scenario.trials; warns, goes in the next release
backend: null         # the old name of sim.backend; the same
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
