# @package _global_
# The paper's setup, as it states it: its task (raw state, ±5 % RPM, truncations, yaw weight 1,
# unscaled rewards), Table I's PPO, the ECR-plateau stop rule and Ω1 → Ω2 → Ω3 with Ω2 fixed
# from the start (no warm-up, no growth). Here it does not learn to fly (docs/results.md):
#   quadcurr train experiment=paper
defaults:
  - override /task: paper
  - override /ppo: paper
  - override /budget: paper

ppo:
  log_std_init: 0.0
curriculum:
  warmup: false
  stages:
    omega2:
      autocurriculum: null
