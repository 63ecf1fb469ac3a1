# The paper's baseline: Ω3 from scratch, one stage.
defaults:
  - /stage@stages.omega3: omega3_velocity
name: one_stage
stages:
  omega3:
    stop: {max_timesteps: 10_000_000}   # about what three_stage spends in all (docs/)
