# A corner of dynamics/realistic.yaml alone, the rest as the vehicle: the least yaw authority, a torque-to-thrust ratio of 0.004 m (on cf21).
defaults:
  - nominal
  - _self_
name: weak_yaw
torque_scale: 0.5441538
