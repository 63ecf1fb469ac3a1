# @package _global_
# The paper's setup, as it states it: its task (raw state, ±5 % RPM, truncations, yaw weight 1,
# unscaled rewards), Table I's PPO, the ECR-plateau stop rule and Ω1 → Ω2 → Ω3 with Ω2 fixed
# from the start (no warm-up, no growth). Here it does not learn to fly (docs/results.md):
#   quadcurr train experiment=paper
defaults:
  - override /ppo: paper
  - override /budget: paper

task:
  reward_scale: 1.0
  observation: {kind: paper, clip_position: null}
  action: {scale: 0.05}
  out_of_bounds: truncate
  tilt_limit: truncate
  reward: {yaw_weight: 1.0}
ppo:
  log_std_init: 0.0
curriculum:
  warmup: false
  stages:
    omega2:
      autocurriculum: null
