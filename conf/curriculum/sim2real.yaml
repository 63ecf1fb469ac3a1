# Towards a real Crazyflie (experimental; docs/robustness-2026-12-17.md): three_stage's stages
# on the model, then Ω3 again with the observers correcting the RPMs (thrust, weight, unequal
# motors) and the previous action added to what the policy observes (its inputs widened with
# zero weights), on motors from instant to 100 ms and 0–40 ms latency, a share of the drones
# flying the model itself so the policy keeps it. The observers stay on in the deployed policy
# and its export. Not in training: state noise (measured: it costs the slow motors more than
# it gives under noise), the constant force and the target shift against it.
defaults:
  - /stage@stages.warmup: warmup_hover
  - /stage@stages.omega1: omega1_hover
  - /stage@stages.omega2: omega2_pose
  - /stage@stages.omega3: omega3_velocity
  - /stage@stages.lag_memory: omega3_velocity
  - /dynamics@stages.lag_memory.check_dynamics.model: nominal
  - /dynamics@stages.lag_memory.check_dynamics.slow_motors: slow_motors
  - /dynamics@stages.lag_memory.check_dynamics.latency_40ms: latency_40ms
  - /dynamics@stages.lag_memory.check_dynamics.noisy_estimate: noisy_estimate
name: sim2real
stages:
  lag_memory:
    task:
      action:
        observers: {lift_tau: 0.3, torque_tau: 0.3, motor_tau: 0.1}
      observation: {previous_action: true}
    dynamics:
      motor_tau_up_s: [0.0, 0.1]
      motor_tau_down_s: [0.0, 0.1]
      latency_s: [0.0, 0.04]
      nominal_share: 0.3    # without it the lag-trained policy loses the model (4–11 points on every corner)
    ppo: {learning_rate: 1.0e-4}  # P6 at 3e-4 lost its gain within 0.5 M samples
    stop: {max_timesteps: 3_000_000}
