# Robust to the real Crazyflie: skip_omega2's stages on the model, then Ω3 again under the model
# mismatch of `dynamics`, widened stage by stage (spread 0.25 → 0.5 → 1). Needs a policy with
# memory (task.observation.integral_gain, previous_action) to remove constant offsets.
defaults:
  - /learning@_here_: unpinned  # the settings it was measured with
  - /stage@stages.warmup: warmup_hover
  - /stage@stages.omega1: omega1_hover
  - /stage@stages.omega3: omega3_velocity
  - /stage@stages.omega3_mismatch25: omega3_velocity
  - /stage@stages.omega3_mismatch50: omega3_velocity
  - /stage@stages.omega3_mismatch100: omega3_velocity
name: robust
stages:
  warmup:
    dynamics: {spread: 0.0}
  omega1:
    dynamics: {spread: 0.0}
  omega3:
    dynamics: {spread: 0.0}
  omega3_mismatch25:
    dynamics: {spread: 0.25}
    stop: {max_timesteps: 4_000_000}
  omega3_mismatch50:
    dynamics: {spread: 0.5}
    stop: {max_timesteps: 4_000_000}
  omega3_mismatch100:
    dynamics: {spread: 1.0}
    stop: {max_timesteps: 6_000_000}
