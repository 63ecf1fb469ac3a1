# One corner of dynamics/stress.yaml alone, the rest as the model: every motor's thrust coefficient ×0.9 (a sagging battery, worn propellers).
defaults:
  - nominal
  - _self_
name: weak_motors
thrust_scale: 0.9
