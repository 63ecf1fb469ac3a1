# The PID for a vehicle that differs from the model: a disturbance observer for thrust, weight
# and force offsets, a yaw integrator for unequal motors. Gains: the best of 334 random sets
# by the worst of three scores (`scenario=mismatch scenario.held_out.spread=0.5`,
# `dynamics=slow_motors`, `dynamics=noisy_estimate`; 60 trials each, vector backend, seed 0);
# measured on other draws in docs/robustness-2026-12-15.md.
defaults:
  - pid
  - _self_
position_p: [2.5, 2.5, 6.03]
position_d: [2.78, 2.78, 3.36]
max_tilt_deg: 10.44
tilt_p: 113.8
tilt_d: 24.28
yaw_p: 22.84
yaw_i: 35.64
yaw_integral_limit: 2.22
yaw_d: 5.56
disturbance_tau: 0.258
