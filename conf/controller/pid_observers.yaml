# The PID for a vehicle that differs from the model: a disturbance observer for thrust, weight
# and force offsets, a torque observer (with a model of lagging motors) for unequal motors, a
# yaw integrator. Gains: a random search (600 sets) and two local refinements (400 and 500
# sets) by the worst of nine scores (dynamics nominal, weak_motors, strong_motors, heavy,
# slow_motors, latency_40ms, noisy_estimate and `scenario=mismatch scenario.held_out.spread=0.5`;
# 60 trials each, vector backend, seed 0); measured on other draws in
# docs/notes/robustness-2026-12-15.md.
defaults:
  - pid
  - _self_
position_p: [3.317, 3.317, 4.562]
position_d: [3.654, 3.654, 2.677]
max_tilt_deg: 11.63
tilt_p: 89.24
tilt_d: 18.36
yaw_p: 26.45
yaw_i: 17.82
yaw_integral_limit: 2.974
yaw_d: 6.966
disturbance_tau: 0.66
torque_disturbance_tau: 0.341
torque_model_tau: 0.099
