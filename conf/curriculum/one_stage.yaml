# The paper's baseline: Ω3 from scratch, one stage.
defaults:
  - /stage@stages.omega3: omega3_velocity
name: one_stage
stages:
  omega3:
    stop: {max_timesteps: 16_000_000}   # the three-stage curriculum's total default budget
