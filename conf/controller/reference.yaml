# A reference controller told each trial's true dynamics (quadcurr/controllers/reference.py):
# LQR per drone on its true linearized model with the motors' lag and the latency, the exact
# equilibrium, and an exact predictor of the motors. Not deployable: the frontier's yardstick.
# Weights: the deviation that costs one unit.
name: reference
position_m: 0.1
altitude_m: 0.1
tilt_rad: 0.1
yaw_rad: 0.05
velocity_mps: 0.3
rates_radps: 2.0
motor_share: 0.5      # of hover RPM
command_share: 0.1    # of hover RPM
position_clip_m: 0.4  # the position error fed back is saturated here
yaw_clip_deg: 60.0
integral_m_s: 0.2       # the integral of the position (m·s) and yaw (rad·s) errors
integral_zone_m: 0.1    # it integrates only this close to the target
assumed_latency_s: 0.0  # controller=lqr: the latency (s) it designs for; the reference is told each drone's
assumed_motor_tau_up_s: null    # controller=lqr: the motors' time constants it designs for (s); null: the vehicle's
assumed_motor_tau_down_s: null
