# One corner of dynamics/stress.yaml alone, the rest as the model: first-order motors with a 0.1 s time constant, rising and falling.
defaults:
  - nominal
  - _self_
name: slow_motors
motor_tau_up_s: 0.1
motor_tau_down_s: 0.1
