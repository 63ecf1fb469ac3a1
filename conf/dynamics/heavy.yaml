# One corner of dynamics/stress.yaml alone, the rest as the model: 20 % more mass (battery and decks), inertia as the model.
defaults:
  - nominal
  - _self_
name: heavy
mass_scale: 1.2
