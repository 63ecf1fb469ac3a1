# The real-Crazyflie curriculum: three_stage's stages flown on the vehicle as modelled (cf21:
# its slow motors, weak yaw and thrust curve); then Ω3 while latency, a constant force and the
# estimate's noise grow from zero (conf/dynamics/onboard.yaml); then Ω3 while the spread of
# stock Crazyflie 2.1s (conf/dynamics/realistic.yaml) grows from the model to all of it. The
# policy observes an integral of the position and yaw error and its last four actions;
# disturbance observers correct its RPMs for the thrust and torque the model did not predict
# (the drone's weight, battery, unequal motors). In the last two stages it also observes the
# angular velocities of its last four steps: beside its actions, how the drone answered them
# (late, on slow motors), which the drones of the realistic spread differ in; the model stages
# learn without them (from the start they slowed Ω2). The last two stages' spec checks fly the
# model and their set (the realistic stage also its weak-yaw corner, which a long stage
# otherwise trades for the rest) and hand on the policy whose worst set is best; that stage
# trains on yaw weaker than the spread's weakest. 29–35 M samples, 27–30 min with two runs
# sharing two cores. Measured in docs/notes/crazyflie-2026-12-22.md, rate-history-2026-12-24.md
# and weak-yaw-2026-12-25.md.
defaults:
  - /stage@stages.warmup: warmup_hover
  - /stage@stages.omega1: omega1_hover
  - /stage@stages.omega2: omega2_pose
  - /stage@stages.omega3: omega3_velocity
  - /stage@stages.onboard: omega3_velocity
  - /dynamics@stages.onboard.dynamics: onboard
  - /dynamics@stages.onboard.check_dynamics.model: nominal
  - /dynamics@stages.onboard.check_dynamics.onboard: onboard
  - /stage@stages.realistic: omega3_velocity
  - /dynamics@stages.realistic.dynamics: realistic
  - /dynamics@stages.realistic.check_dynamics.model: nominal
  - /dynamics@stages.realistic.check_dynamics.realistic: realistic
  - /dynamics@stages.realistic.check_dynamics.weak_yaw: weak_yaw
name: crazyflie
warmup: true
task:
  action:
    observers: {lift_tau: 0.3, torque_tau: 0.3, motor_tau: 0.15}  # motor_tau: cf21's 0.108–0.136 s and the spread's
  observation:
    integral_gain: 2.0      # 1/(m·s): the integral removes what the observers leave (a horizontal force)
    integral_zone: 0.1      # m: it integrates only near the target (no wind-up on the way in)
    integral_limit: 0.3     # m·s
    action_history: 4       # what is still on its way through 0.1–0.3 s motors
stages:
  warmup:
    enabled: ${curriculum.warmup}
  omega2:
    autocurriculum:
      step: 0.1
      every: 100_000
      phases: [[position, attitude, yaw]]
      growing_out_of_bounds: truncate
    stop: {max_timesteps: 3_000_000}
  onboard:                  # latency and force need long: difficulty 0.6 from 0.8 M to 8.5 M, then 0.9
    task:
      observation: {rate_history: 4}
    autocurriculum:
      step: 0.1
      every: 100_000
      phases: []
    dynamics:
      nominal_share: 0.2
    stop: {max_timesteps: 12_000_000}
  realistic:
    task:
      observation: {rate_history: 4}
    autocurriculum:
      step: 0.1
      every: 100_000
      phases: []            # the whole Ω3 domain from the start; only the spread grows
    dynamics:
      nominal_share: 0.2
      torque_scale: [0.45, 1.0883076]   # below the spread's 0.544 (0.004 m): the weak-yaw end is not an edge
    stop: {max_timesteps: 14_000_000}
