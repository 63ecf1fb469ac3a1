# @package _global_
# Training for the Crazyflie that exists: a stock Crazyflie 2.1 as flown (vehicle=cf21) through
# curriculum=crazyflie (the model, then latency and force, then the realistic spread):
#   quadcurr train experiment=crazyflie
defaults:
  - override /vehicle: cf21
  - override /curriculum: crazyflie
