# A corner of dynamics/realistic.yaml alone, the rest as the vehicle: the most yaw authority, 0.008 m (on cf21).
defaults:
  - nominal
  - _self_
name: strong_yaw
torque_scale: 1.0883076
