# Cascaded position → attitude PID with an X-configuration mixer (quadcurr/controllers/pid.py).
name: pid
position_p: [4.0, 4.0, 6.0]
position_i: [0.2, 0.2, 1.0]
position_d: [3.5, 3.5, 4.5]
integral_limit: 0.05
integral_zone: 0.1
max_tilt_deg: 12.0
tilt_p: 100.0
tilt_i: 0.0          # 1/s³, roll/pitch integral of the tilt error
tilt_integral_limit: 0.2
tilt_d: 18.0
yaw_p: 16.0
yaw_i: 0.0           # 1/s³, yaw integral (within integral_zone)
yaw_integral_limit: 0.5
yaw_d: 8.0
max_yaw_error_deg: 45.0
disturbance_tau: null  # s: a disturbance observer's time constant (null: off)
disturbance_limit: 4.0 # m/s², per axis
torque_disturbance_tau: null   # s: the same for body angular acceleration (null: off)
torque_disturbance_limit: 60.0 # rad/s², per body axis
torque_model_tau: 0.0           # s: the motor lag the torque observer expects (0: instant)
rpm_band: null        # null: 0 … max RPM; 0.05: the policy's ±5 % around hover
