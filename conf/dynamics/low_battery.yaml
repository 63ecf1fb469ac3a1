# A corner of dynamics/realistic.yaml alone, the rest as the vehicle: every motor's thrust 7 % low (a battery after voltage compensation).
defaults:
  - nominal
  - _self_
name: low_battery
common_thrust_scale: 0.93
