# @package _global_
# Each stage's own stop criteria (conf/stage/*.yaml) decide.
budget:
  stop: {}
  checkpoint_every: 500_000
