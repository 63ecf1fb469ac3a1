# A vertex of dynamics/realistic.yaml that no corner alone shows: the latency of latency_20ms with
# the motors of slowest_motors (rising in 0.15 s, falling in 0.30 s), the rest as the vehicle.
# Each end alone holds; together they flip the default policy (docs/notes/what-limits-2026-12-25.md).
defaults:
  - nominal
  - _self_
name: latency_slowest_motors
latency_s: 0.02
motor_tau_up_s: 0.15
motor_tau_down_s: 0.30
