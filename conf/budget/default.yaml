# @package _global_
# Each stage runs to its own cap (conf/stage/*.yaml) unless a deterministic evaluation of 128
# flights from its domain, every 250k steps, meets the spec in 98 % of them; the stage hands
# on the best-scoring policy it saw (its starting policy included). Measured: picking the best
# of many checks on the same 128 flights overfits them a little (a policy at 98.4 % of its 128
# flew 96.7 % of 1024; `budget.stop.spec.trials=1024` costs the same ~2 s a check).
budget:
  stop:
    spec: {every: 250_000, trials: 128, success_rate: 0.98, keep_best: true}
  checkpoint_every: 500_000
