# Crazyflie 2.x in X configuration (paper Table III; kf, km from gym-pybullet-drones' cf2x).
# The one source of the physical parameters: both simulator backends read them from here.
name: cf2x
mass: 0.027                 # kg
inertia: [1.395e-5, 1.436e-5, 2.173e-5]  # kg m^2, Ixx Iyy Izz (principal axes = body axes)
kf: 3.16e-10                # N / RPM^2, thrust per motor = kf rpm^2 along body z
km: 7.94e-12                # N m / RPM^2, reaction torque per motor = km rpm^2 about body z
gravity: 9.8                # m/s^2, as gym-pybullet-drones
thrust_to_weight: 2.25      # sets the maximum RPM
# Crazyflie motor order: 0 front-right, 1 back-right, 2 back-left, 3 front-left.
# x, y in m: the arm (39.73 mm, centre to motor) / sqrt 2, rounded as in the cf2x URDF;
# spin = sign of its yaw torque. (Propeller radius 23.1 mm: no model here uses it.)
motors:
  - {x: 0.028, y: -0.028, spin: -1}
  - {x: -0.028, y: -0.028, spin: 1}
  - {x: -0.028, y: 0.028, spin: -1}
  - {x: 0.028, y: 0.028, spin: 1}
collision_box: [0.08, 0.08, 0.025]  # m, PyBullet collision box; its bottom face is at the CoM height
