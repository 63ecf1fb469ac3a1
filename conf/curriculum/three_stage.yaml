# The paper's curriculum Ω1 → Ω2 → Ω3, each stage from the previous stage's policy, behind a
# short warm-up that is not in the paper: Ω1 from the ground converges to sitting still
# (+25 a step, ECR exactly 3750). `curriculum.warmup=false` runs the
# paper's three stages alone. Stages run in the order listed; `stages.<name>.<key>` overrides.
defaults:
  - /stage@stages.warmup: warmup_hover
  - /stage@stages.omega1: omega1_hover
  - /stage@stages.omega2: omega2_pose
  - /stage@stages.omega3: omega3_velocity
name: three_stage
warmup: true
stages:
  warmup:
    enabled: ${curriculum.warmup}
  omega2:
    # Ω2 rarely meets its own check: with the stage's 5 M cap, seed 0 spent all 5 M below the
    # Ω1 policy it started from, which keep-best then handed on; within 1 M, three seeds of
    # five improved on their start (docs/speed-2026-12-17.md). 5 M as before:
    # `curriculum.stages.omega2.stop.max_timesteps=5000000`.
    stop: {max_timesteps: 1_000_000}
