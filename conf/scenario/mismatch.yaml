# The robust protocol (robust.yaml) flown by a different Crazyflie every trial: each draws its
# own mass, inertia, motor coefficients, motor time constants, latency, force and observation
# noise from held_out (dynamics/crazyflie.yaml), reproducibly from `seed=`.
defaults:
  - robust
  - /dynamics@held_out: crazyflie
  - _self_
name: mismatch
