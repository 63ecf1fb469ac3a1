# Towards a real Crazyflie (experimental; docs/robustness-2026-12-17.md): three_stage's stages
# on the model, then Ω3 again with the observers correcting the RPMs (thrust, weight, unequal
# motors) and the previous action added to what the policy observes (its inputs widened with
# zero weights), on motors from instant to 150 ms, 0–40 ms latency and the Crazyflie's state
# noise, with a share of the drones flying the model itself so the policy keeps it. The
# observers stay on in the deployed policy and its export.
defaults:
  - /stage@stages.warmup: warmup_hover
  - /stage@stages.omega1: omega1_hover
  - /stage@stages.omega2: omega2_pose
  - /stage@stages.omega3: omega3_velocity
  - /stage@stages.lag_memory: omega3_velocity
name: sim2real
stages:
  lag_memory:
    task:
      action:
        observers: {lift_tau: 0.3, torque_tau: 0.3, motor_tau: 0.1}
      observation: {previous_action: true}
    dynamics:
      motor_tau_up_s: [0.0, 0.15]
      motor_tau_down_s: [0.0, 0.15]
      latency_s: [0.0, 0.04]
      observation_noise: {position_m: 0.002, attitude_rad: 0.02, velocity_mps: 0.02, rates_radps: 0.02}
      nominal_share: 0.3    # without it the lag-trained policy loses the model (4–11 points on every corner)
    ppo: {learning_rate: 1.0e-4}  # P6 at 3e-4 lost its gain within 0.5 M samples
    stop: {max_timesteps: 3_000_000}
