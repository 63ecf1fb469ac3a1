# The real-Crazyflie curriculum with its last stages learned by imitation: crazyflie's three
# stages on the model (PPO), then one stage that imitates the reference controller, told each
# drone's true dynamics, on the realistic spread (DAgger, training/distill.py). The student
# observes the last eight actions and angular velocities (0.27 s: what slow motors still have
# on the way), which it learns to use from the teacher's actions.
defaults:
  - crazyflie
  - /stage@stages.distill: omega3_velocity
  - /dynamics@stages.distill.dynamics: realistic
  - /dynamics@stages.distill.check_dynamics.model: nominal
  - /dynamics@stages.distill.check_dynamics.realistic: realistic
  - _self_
name: crazyflie_distill
stages:
  onboard:
    enabled: false
  realistic:
    enabled: false
  distill:
    task:
      observation: {rate_history: 8, action_history: 8}
    distill:                # training/distill.py
      iterations: 12
      flights: 300          # per iteration, each a different stock Crazyflie
      seconds: 8.0
      teacher_share: [1.0, 0.5, 0.25, 0.0]   # per iteration, the last repeating
      epochs: 30
      learning_rate: 1.0e-3
      batch_size: 4096
