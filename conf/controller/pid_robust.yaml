# The PID with integral action on every axis (position, tilt, yaw), for a vehicle that differs
# from the model. Gains: the best of a random search of 120 gain sets (docs/robustness-2026-12-15.md),
# scored on `scenario=mismatch scenario.held_out.spread=0.25` (60 trials, vector backend).
defaults:
  - pid
  - _self_
position_p: [5.253, 5.253, 7.101]
position_i: [2.042, 2.042, 2.832]
position_d: [2.761, 2.761, 3.928]
integral_limit: 0.614
integral_zone: 0.259
max_tilt_deg: 10.339
tilt_p: 119.269
tilt_i: 673.692
tilt_integral_limit: 0.385
tilt_d: 19.26
yaw_p: 17.754
yaw_i: 8.352
yaw_integral_limit: 0.554
yaw_d: 7.077
