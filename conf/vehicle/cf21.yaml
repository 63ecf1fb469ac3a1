# A stock Crazyflie 2.1 as it is flown (battery and a positioning deck, brushed motors with the
# stock propellers), from one published identification throughout: utiasDSL's drone-models
# (PyPI drone-models 0.1.0, drone_models/data/params.toml, entry cf2x_L250), where the others
# are quoted for comparison. Where the identifications disagree, conf/dynamics/realistic.yaml
# spans them all with a margin; the policy is trained on that spread, not on this point alone.
name: cf21
mass: 0.0319                # kg (drone-models cf2x_L250; RAPTOR's Crazyflie 0.0306; bare 0.027)
# kg m^2 (drone-models cf2x_L250, marked to-be-checked there; Förster 2015, a 27 g CF 2.0:
# 16.57e-6, 16.66e-6, 29.26e-6; RLtools' L2F: 9.42e-6, 9.64e-6, 17.46e-6)
inertia: [16.8e-6, 16.8e-6, 29.8e-6]
# N per motor at the motor's speed in RPM (drone-models rpm2thrust; 0.0782 N, a quarter of
# the weight, at 18 968 RPM)
thrust: {quadratic: 2.4582929831265485e-10, linear: -5.382196214637237e-7, constant: 0.0}
torque_to_thrust: 0.007350862856566459  # m (drone-models thrust2torque; L2F 0.0047, the firmware's 0.0060)
max_rpm: 23215.8            # where the curve gives drone-models' thrust_max, 0.12 N: thrust-to-weight 1.53
# First-order motors (drone-models rotor_dyn_coef): speeding up d rpm/dt = 7.356 (cmd − rpm),
# tau = 0.136 s; slowing down d rpm/dt = 2.444e-4 (cmd² − rpm²), linearised at hover
# tau = 1 / (2 · 2.444e-4 · 18 968) = 0.108 s. RAPTOR identifies 55 ms rising and 249 ms
# falling, RLtools' crazyflie.h 72 ms, L2F 150 ms: the spread covers all of them.
motor_tau_up_s: 0.136
motor_tau_down_s: 0.108
gravity: 9.81               # m/s^2, as every identification above
# Crazyflie motor order: 0 front-right, 1 back-right, 2 back-left, 3 front-left; spin = sign of
# its yaw torque. x, y in m: 92 mm motor to motor on the diagonal (Bitcraze), 46 mm / sqrt 2
# (drone-models L = 0.03253).
motors:
  - {x: 0.03253, y: -0.03253, spin: -1}
  - {x: -0.03253, y: -0.03253, spin: 1}
  - {x: -0.03253, y: 0.03253, spin: -1}
  - {x: 0.03253, y: 0.03253, spin: 1}
collision_box: [0.092, 0.092, 0.029]  # m, the frame's footprint and height; its bottom face at the CoM height
