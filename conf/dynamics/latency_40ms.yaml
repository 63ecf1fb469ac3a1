# One corner of dynamics/stress.yaml alone, the rest as the model: 40 ms from command to motors.
defaults:
  - nominal
  - _self_
name: latency_40ms
latency_s: 0.04
