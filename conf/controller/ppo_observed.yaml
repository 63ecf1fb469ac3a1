# The old name of `controller=ppo observers={...}` (a learned policy whose RPMs a motor
# correction after it adjusts; `observers={}` takes the defaults, the values below): warns, goes
# in the next release.
name: ppo_observed
lift_tau: 0.3        # s, thrust/weight observer (null: off)
lift_limit: 4.0      # m/s²
torque_tau: 0.3      # s, torque observer (null: off)
torque_limit: 60.0   # rad/s², per body axis
motor_tau: 0.1       # s, the motor lag the torque observer expects (0: instant)
horizontal_stiffness: null  # 1/s²: the target moves by −(horizontal disturbance)/this (a constant force); null: off
