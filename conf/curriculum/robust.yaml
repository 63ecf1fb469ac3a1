# Robust to the real Crazyflie: skip_omega2's stages on the model, then Ω3 again under the model
# mismatch of `dynamics`, widened stage by stage (spread 0.25 → 0.5 → 1). Needs a policy with
# memory (task.observation.integral_gain, previous_action) to remove constant offsets.
defaults:
  - /stage@stages.warmup: warmup_hover
  - /stage@stages.omega1: omega1_hover
  - /stage@stages.omega3: omega3_velocity
  - /stage@stages.omega3_mismatch25: omega3_velocity
  - /stage@stages.omega3_mismatch50: omega3_velocity
  - /stage@stages.omega3_mismatch100: omega3_velocity
name: robust
# as measured (docs/robustness-2026-12-15.md): the unpinned actor, the 0.3 m position clip and PPO's step of
# the paper (learning rate 3e-4, clip 0.2, no entropy bonus), the defaults before
# docs/hover-pin-2026-12-18.md and docs/ppo-loop-2026-12-18.md; whether this curriculum gains
# from today's is not measured
ppo: {pin_hover: false, learning_rate: 3.0e-4, clip_range: 0.2, ent_coef: 0.0}
task: {observation: {clip_position: 0.3}}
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
