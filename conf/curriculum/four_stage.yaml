# The paper's curriculum behind a warm-up stage: warm-up → Ω1 → Ω2 → Ω3.
defaults:
  - /stage@stages.warmup: warmup_hover
  - /stage@stages.omega1: omega1_hover
  - /stage@stages.omega2: omega2_pose
  - /stage@stages.omega3: omega3_velocity
name: four_stage
