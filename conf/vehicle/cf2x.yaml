# Crazyflie 2.x in X configuration as gym-pybullet-drones models it (its cf2x.urdf): the paper's
# vehicle (Table III) and Table II's. 27 g bare, instant motors, thrust-to-weight 2.25, and
# 4–5× the yaw authority of any identified Crazyflie (conf/vehicle/cf21.yaml is one as flown).
# The one source of the physical parameters: both simulator backends read them from here.
name: cf2x
mass: 0.027                 # kg
inertia: [1.395e-5, 1.436e-5, 2.173e-5]  # kg m^2, Ixx Iyy Izz (principal axes = body axes)
thrust: {quadratic: 3.16e-10, linear: 0.0, constant: 0.0}  # N per motor = kf rpm^2 (kf of cf2x.urdf)
torque_to_thrust: 0.02512658227848101  # m, km / kf = 7.94e-12 / 3.16e-10 (cf2x.urdf)
max_rpm: 21702.64377525105  # sqrt(2.25 m g / (4 kf)): thrust-to-weight 2.25, as gym-pybullet-drones sets MAX_RPM
motor_tau_up_s: 0.0         # instant motors: the RPM commanded acts at once
motor_tau_down_s: 0.0
gravity: 9.8                # m/s^2, as gym-pybullet-drones
# Crazyflie motor order: 0 front-right, 1 back-right, 2 back-left, 3 front-left.
# x, y in m: the arm (39.73 mm, centre to motor) / sqrt 2, rounded as in the cf2x URDF;
# spin = sign of its yaw torque. (Propeller radius 23.1 mm: no model here uses it.)
motors:
  - {x: 0.028, y: -0.028, spin: -1}
  - {x: -0.028, y: -0.028, spin: 1}
  - {x: -0.028, y: 0.028, spin: -1}
  - {x: 0.028, y: 0.028, spin: 1}
collision_box: [0.08, 0.08, 0.025]  # m, PyBullet collision box; its bottom face is at the CoM height
