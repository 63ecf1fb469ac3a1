# The real-Crazyflie curriculum: three_stage's stages flown on the vehicle as modelled (cf21:
# its slow motors, weak yaw and thrust curve), with an integral of the position and yaw error
# and the last four actions in what the policy observes. From Ω2 on every episode flies a
# Crazyflie drawn from the realistic spread of stock Crazyflie 2.1s
# (conf/dynamics/realistic.yaml), the spread growing with Ω2's domain from the model to all of
# it; Ω3's spec checks fly the model and the spread and hand on the policy whose worse set is
# best. An integral learnt on the model alone is never used: trained without offsets, such a
# policy meets the spec on none of the spread.
defaults:
  - /stage@stages.warmup: warmup_hover
  - /stage@stages.omega1: omega1_hover
  - /stage@stages.omega2: omega2_pose
  - /dynamics@stages.omega2.dynamics: realistic
  - /stage@stages.omega3: omega3_velocity
  - /dynamics@stages.omega3.dynamics: realistic
  - /dynamics@stages.omega3.check_dynamics.model: nominal
  - /dynamics@stages.omega3.check_dynamics.realistic: realistic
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
    stop: {max_timesteps: 4_000_000}
  omega3:
    dynamics:
      nominal_share: 0.2
    stop: {max_timesteps: 10_000_000}
