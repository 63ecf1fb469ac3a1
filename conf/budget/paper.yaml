# @package _global_
# The paper's rule: a stage ends when its ECR has been stable for at least 1M steps,
# capped at 30M steps a stage.
budget:
  stop:
    max_timesteps: 30_000_000
    min_timesteps: 1_000_000
    plateau: {window: 1_000_000, tolerance: 0.05}
  checkpoint_every: 1_000_000
