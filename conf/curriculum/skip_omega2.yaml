# Ablation: no pose stage, Ω1 → Ω3.
defaults:
  - /stage@stages.omega1: omega1_hover
  - /stage@stages.omega3: omega3_velocity
name: skip_omega2
