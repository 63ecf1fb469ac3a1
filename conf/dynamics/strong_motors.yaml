# One corner of dynamics/stress.yaml alone, the rest as the model: every motor's thrust coefficient ×1.1 (a fresh battery, new propellers).
defaults:
  - nominal
  - _self_
name: strong_motors
thrust_scale: 1.1
