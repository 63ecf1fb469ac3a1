# @package _global_
# A first look and for tests: every stage a few thousand steps, no other stop rule.
budget:
  stop:
    max_timesteps: 4096
    min_timesteps: 0
    plateau: null
    spec: null
  checkpoint_every: 2048
ppo:                  # one small rollout per update, so a stage really stops near the cap
  n_envs: 32
  n_steps: 64
  batch_size: 1024
evaluation:           # the final evaluation on the fast backend
  backend: vector
