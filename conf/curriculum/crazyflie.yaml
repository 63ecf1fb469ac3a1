# The real-Crazyflie curriculum: three_stage's stages flown on the vehicle as modelled (cf21:
# its slow motors, weak yaw and thrust curve), with an integral of the position and yaw error
# and the last four actions in what the policy observes, then Ω3 once more on the realistic
# spread of stock Crazyflie 2.1s (conf/dynamics/realistic.yaml), a share of the drones flying
# the model itself. That stage's spec checks fly the model and the spread and hand on the
# policy whose worse set is best.
defaults:
  - /stage@stages.warmup: warmup_hover
  - /stage@stages.omega1: omega1_hover
  - /stage@stages.omega2: omega2_pose
  - /stage@stages.omega3: omega3_velocity
  - /stage@stages.realistic: omega3_velocity
  - /dynamics@stages.realistic.dynamics: realistic
  - /dynamics@stages.realistic.check_dynamics.model: nominal
  - /dynamics@stages.realistic.check_dynamics.realistic: realistic
name: crazyflie
warmup: true
task:
  observation:
    integral_gain: 2.0      # 1/(m·s): the integral removes the thrust, mass and force offsets
    integral_zone: 0.1      # m: it integrates only near the target (no wind-up on the way in)
    integral_limit: 0.3     # m·s
    previous_action: true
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
  realistic:
    dynamics:
      nominal_share: 0.2
    stop: {max_timesteps: 6_000_000}
