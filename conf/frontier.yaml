# quadcurr frontier: success against the spread of the vehicles flown, per controller and control
# rate (docs/specification.md §3). Each point is `quadcurr evaluate scenario=mismatch` with its
# held-out set at that spread; the controllers are configured as in conf/controller/.
defaults:
  - evaluate
  - /dynamics@sets.realistic: realistic
  - /dynamics@sets.stress: stress
  - /controller@controllers.ppo: ppo
  - /controller@controllers.pid: pid
  - /controller@controllers.pid_observers: pid_observers
  - /controller@controllers.lqr: lqr
  - /controller@controllers.reference: reference
  - _self_
  - override scenario: mismatch
spreads: [0.0, 0.25, 0.5, 0.75, 1.0]  # of the first set: 0 the model, 1 all of it
control_hz: [30, 120]  # every controller at each; a learned policy only at the rate it was trained at
scenario:
  trials: 300
sim:
  backend: vector      # the frontier is many evaluations; the agreement test ties it to PyBullet
progress: true
mlflow:
  enabled: false

hydra:
  run:
    dir: runs/frontier/${now:%Y-%m-%d_%H-%M-%S-%f}
