# @package _global_
# Each stage runs to its own cap (conf/stage/*.yaml) unless a deterministic evaluation of 1024
# flights from its domain, every 250k steps, meets the spec in 98 % of them; the stage hands
# on the best-scoring policy it saw (its starting policy included). 1024, not 128: picking the
# best of many checks on the same 128 flights overfitted them (seed 1's Ω3 stopped at 98.4 % of
# its 128, which were 96.7 % of 1024; it scored 94.4 % of 1000 robust trials, 97.0 % with 1024).
# The flights cost the same ~2 s a check either way.
budget:
  stop:
    spec: {every: 250_000, trials: 1024, success_rate: 0.98, keep_best: true}
  checkpoint_every: 500_000
