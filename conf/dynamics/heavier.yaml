# A corner of dynamics/realistic.yaml alone, the rest as the vehicle: 10 % more mass (a heavier deck or battery).
defaults:
  - nominal
  - _self_
name: heavier
mass_scale: 1.1
