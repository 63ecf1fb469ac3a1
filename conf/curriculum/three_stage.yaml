# The paper's curriculum: Ω1 → Ω2 → Ω3, each stage from the previous stage's policy.
# Stages run in the order listed; `stages.<name>.<key>` below a stage overrides it.
defaults:
  - /stage@stages.omega1: omega1_hover
  - /stage@stages.omega2: omega2_pose
  - /stage@stages.omega3: omega3_velocity
name: three_stage
