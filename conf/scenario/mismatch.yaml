# The robust protocol (robust.yaml) flown by a different Crazyflie every trial: each draws its
# own mass, inertia, motor coefficients, motor time constants, latency, force and observation
# noise from held_out (dynamics/realistic.yaml; dynamics/stress.yaml is the wide set), reproducibly from `seed=`.
defaults:
  - robust
  - /dynamics@held_out: realistic
  - _self_
name: mismatch
