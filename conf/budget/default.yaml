# @package _global_
# Each stage runs to its own cap (conf/stage/*.yaml) unless a deterministic evaluation of 128
# flights from its domain, every 250k steps, meets the spec in 98 % of them; the stage hands
# on the best-scoring policy it saw (its starting policy included).
budget:
  stop:
    spec: {every: 250_000, trials: 128, success_rate: 0.98, keep_best: true}
  checkpoint_every: 500_000
