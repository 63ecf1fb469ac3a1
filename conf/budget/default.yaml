# @package _global_
# Each stage runs to its own cap (conf/stage/*.yaml) unless a deterministic evaluation of 1024
# flights from its domain, every 250k steps, meets the spec in 98 % of them; the stage hands
# on the best-scoring policy it saw (its starting policy included). Many checks on few flights
# flatter the one picked as best, hence 1024 (docs/notes/results-2026-12-14.md).
budget:
  stop:
    spec: {every: 250_000, trials: 1024, seconds: 8.0, success_rate: 0.98, keep_best: true}
  checkpoint_every: 500_000
