# A corner of dynamics/realistic.yaml alone, the rest as the vehicle: 20 ms from command to motors.
defaults:
  - nominal
  - _self_
name: latency_20ms
latency_s: 0.02
