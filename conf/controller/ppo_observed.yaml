# A learned policy (policy=, default the shipped one) with disturbance observers around it:
# its RPMs are corrected by the collective thrust and body torques that cancel what the
# observers measure the model missed (quadcurr/task/observers.py). `quadcurr export observers={...}`
# exports the same controller.
name: ppo_observed
lift_tau: 0.3        # s, thrust/weight observer (null: off)
lift_limit: 4.0      # m/s²
torque_tau: 0.3      # s, torque observer (null: off)
torque_limit: 60.0   # rad/s², per body axis
motor_tau: 0.1       # s, the motor lag the torque observer expects (0: instant)
horizontal_stiffness: null  # 1/s²: the target moves by −(horizontal disturbance)/this (a constant force); null: off
