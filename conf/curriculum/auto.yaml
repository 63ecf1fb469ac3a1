# An automatic curriculum (not in the paper, whose future work it is): one stage whose start
# domain grows by itself from hover at the target to Ω3 (the target domain, with the stage's
# `dynamics` spread if any), raised when the spec success on the current domain passes
# `raise_at` and lowered when it collapses (quadcurr/training/autocurriculum.py). No
# intermediate domains or stage caps; the budget's spec check decides the stop at full
# difficulty. Every change of difficulty: MLflow metric `difficulty` of the stage run.
defaults:
  - /stage@stages.auto: omega3_velocity
name: auto
stages:
  auto:
    autocurriculum:
      start: 0.0          # every start at the target, level and at rest
      step: 0.1
      raise_at: 0.9       # of the check's flights meeting the spec
      lower_at: 0.5
      every: 100_000      # samples between checks below full difficulty
      trials: 256
      phases: [[position, attitude, yaw, velocity]]  # what grows, group after group; the rest start full
      target_share: 0.0   # training starts from the full target domain at any d (checks: the current domain)
      # while d < 1 leaving the exploration region truncates (as in the warm-up and Ω1); at d = 1
      # it terminates, as Ω3's task does (docs/notes/auto-curriculum-2026-12-17.md)
      growing_out_of_bounds: truncate
    task:
      out_of_bounds: terminate  # at d = 1 (Ω3's)
    stop:
      max_timesteps: 30_000_000  # the whole curriculum's cap
