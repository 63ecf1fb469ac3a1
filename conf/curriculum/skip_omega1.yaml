# Ablation: no hover stage, Ω2 → Ω3.
defaults:
  - /stage@stages.omega2: omega2_pose
  - /stage@stages.omega3: omega3_velocity
name: skip_omega1
