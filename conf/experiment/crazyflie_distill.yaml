# @package _global_
# Training for the Crazyflie that exists (vehicle=cf21) whose model stages learn by PPO and
# whose realistic-spread stage imitates the reference controller (curriculum=crazyflie_distill):
# a fifth of experiment=crazyflie's samples, as much of the spread, less of its slowest motors
# (docs/notes/distillation-2026-12-25.md):
#   quadcurr train experiment=crazyflie_distill
defaults:
  - override /vehicle: cf21
  - override /curriculum: crazyflie_distill
