# @package _global_
# A smoke run: a few thousand samples a stage on small rollouts, the final evaluation on the fast
# backend. For checking that a setup runs end to end (the tests' runs), not for results:
#   quadcurr train experiment=smoke [curriculum=...]
defaults:
  - override /budget: smoke

ppo:                  # one small rollout per update, so a stage really stops near the cap
  n_envs: 32
  n_steps: 64
  batch_size: 1024
evaluation:
  backend: vector
