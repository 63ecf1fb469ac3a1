# Ablation: no pose stage, Ω1 → Ω3 (behind the same warm-up as three_stage).
defaults:
  - /stage@stages.warmup: warmup_hover
  - /stage@stages.omega1: omega1_hover
  - /stage@stages.omega3: omega3_velocity
name: skip_omega2
warmup: true
stages:
  warmup:
    enabled: ${curriculum.warmup}
