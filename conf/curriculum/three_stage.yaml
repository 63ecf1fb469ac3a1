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
    # Not in the paper (docs/notes/time-to-spec-2026-12-18.md): Ω2's start domain grows from hover at
    # the target to the whole of Ω2 by measured success, the rule of `curriculum=auto`
    # (training/autocurriculum.py), positions and attitudes together. Fixed Ω2 as in the paper:
    # `'~curriculum.stages.omega2.autocurriculum'`.
    autocurriculum:
      step: 0.1           # of the difficulty, after each check of `every` samples at ≥ raise_at
      every: 100_000
      phases: [[position, attitude, yaw]]
      growing_out_of_bounds: truncate  # as in the warm-up and Ω1 while growing; at d = 1 Ω2's own task
    # growth takes 10 checks at least; the spec check, and so keep-best's choice, starts at
    # d = 1 only: a cap below ~1.2 M would hand on the policy Ω2 started from
    stop: {max_timesteps: 3_000_000}
