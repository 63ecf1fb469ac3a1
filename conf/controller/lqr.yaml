# The reference controller's LQR without each trial's truth (quadcurr/controllers/reference.py):
# a deployable model-based controller, designed for the vehicle's model at the centre of the
# realistic spread of motors and latency (conf/dynamics/realistic.yaml: rising 0.04–0.15 s,
# falling 0.08–0.30 s, latency 0–20 ms), with a stronger integral over a wider zone than the
# reference's, since the offsets are its to find. Designed for no latency and cf21's own motors
# it flips at 20 ms; measured in docs/notes/crazyflie-2026-12-22.md. The design point is cf21's
# spread: on cf2x's instant motors fly it with controller.assumed_motor_tau_up_s=0
# controller.assumed_motor_tau_down_s=0 controller.assumed_latency_s=0.
defaults:
  - reference
  - _self_
name: lqr
integral_m_s: 0.05
integral_zone_m: 0.3
assumed_latency_s: 0.015
assumed_motor_tau_up_s: 0.095
assumed_motor_tau_down_s: 0.19
