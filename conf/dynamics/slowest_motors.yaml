# A corner of dynamics/realistic.yaml alone, the rest as the vehicle: motors rising in 0.15 s and falling in 0.30 s.
defaults:
  - nominal
  - _self_
name: slowest_motors
motor_tau_up_s: 0.15
motor_tau_down_s: 0.30
