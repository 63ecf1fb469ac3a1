# What flying adds to the model before its parameters spread: the realistic set's latency
# (0–20 ms, the policy runs onboard), its constant force (up to 0.01 N per world axis, indoors)
# and its estimate's noise (conf/dynamics/realistic.yaml), on the vehicle exactly as modelled.
# curriculum=crazyflie's onboard stage grows it from zero.
defaults:
  - nominal
  - _self_
name: onboard
latency_s: [0.0, 0.02]
external_force_N: [-0.01, 0.01]
observation_noise: {position_m: 0.001, attitude_rad: 0.01, velocity_mps: 0.01, rates_radps: 0.01}
