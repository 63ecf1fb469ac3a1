# Towards a real Crazyflie (experimental; docs/notes/robustness-2026-12-17.md): three_stage's stages
# on the model; Ω3 once more with the onboard estimate's noise (its checks: the model and the
# noise), because the memory stage mostly keeps the noise robustness it starts with; then Ω3
# again with the observers correcting the RPMs (thrust, weight, unequal motors), the last four
# actions added to what the policy observes (its inputs widened with zero weights) and the
# observed attitude through a complementary filter (the gyro carries it between measurements,
# the measurement corrects it by a tenth a step), on motors from instant to 100 ms, 0–40 ms
# latency and the same noise, a share of the drones flying the model itself so the policy
# keeps it. That stage's spec checks fly the model and three corners and hand on the policy
# whose worst corner is best: slow motors are learnt after ~1–2.5 M samples (without the filter
# the noise check fell as they were). The observers and the filter stay on in the deployed
# policy and its export. Not in training: the constant force and the target shift against it.
defaults:
  - /learning@_here_: unpinned  # the settings it was measured with
  - /stage@stages.warmup: warmup_hover
  - /stage@stages.omega1: omega1_hover
  - /stage@stages.omega2: omega2_pose
  - /stage@stages.omega3: omega3_velocity
  - /stage@stages.omega3_noisy: omega3_velocity
  - /dynamics@stages.omega3_noisy.check_dynamics.model: nominal
  - /dynamics@stages.omega3_noisy.check_dynamics.noisy_estimate: noisy_estimate
  - /stage@stages.lag_memory: omega3_velocity
  - /dynamics@stages.lag_memory.check_dynamics.model: nominal
  - /dynamics@stages.lag_memory.check_dynamics.slow_motors: slow_motors
  - /dynamics@stages.lag_memory.check_dynamics.latency_40ms: latency_40ms
  - /dynamics@stages.lag_memory.check_dynamics.noisy_estimate: noisy_estimate
name: sim2real
stages:
  omega3_noisy:
    dynamics:
      observation_noise: ${curriculum.stages.lag_memory.dynamics.observation_noise}
    stop: {max_timesteps: 1_500_000}  # its checks met 98 % after 0.26–1.05 M samples (4 of 5 seeds)
  lag_memory:
    task:
      action:
        observers: {lift_tau: 0.3, torque_tau: 0.3, motor_tau: 0.1}
      observation:
        action_history: 4           # with one action slow motors came 1.5 M samples later
        attitude_filter_tau: 0.3333333  # gain 0.1 a step: the estimate's attitude noise averaged
        attitude_filter_rates: true # predicted with the rates (no lag): the noise corner held while slow motors are learnt
    dynamics:
      motor_tau_up_s: [0.0, 0.1]
      motor_tau_down_s: [0.0, 0.1]
      latency_s: [0.0, 0.04]
      observation_noise: {position_m: 0.002, attitude_rad: 0.02, velocity_mps: 0.02, rates_radps: 0.02}
      nominal_share: 0.3    # without it the lag-trained policy loses the model (4–11 points on every corner)
    ppo: {learning_rate: 5.0e-5}  # at 1e-4 the noise in training cost the slow motors (3–11 %)
    stop: {max_timesteps: 4_500_000}  # the corners' best balance came at 1.8–4.2 M (3.4–4.2 M without the noise stage)
