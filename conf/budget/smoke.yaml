# @package _global_
# Every stage a few thousand steps, no other stop rule (experiment=smoke adds small rollouts).
budget:
  stop:
    max_timesteps: 4096
    min_timesteps: 0
    plateau: null
    spec: null
  checkpoint_every: 2048
