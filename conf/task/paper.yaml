# The paper's task (§IV): reach T = (0, 0, 1) m at yaw 0 and stay there.
target: {position: [0.0, 0.0, 1.0], yaw_deg: 0.0}
episode_s: 5.0            # = the settling-time specification
max_tilt_deg: 15.0        # |roll| or |pitch| beyond this ends the episode
out_of_bounds: truncate   # leaving the exploration region: truncate (bootstrapped) | terminate
tilt_limit: truncate
reward_scale: 1.0         # the learner sees R · reward_scale; ECR is logged unscaled
action:
  scale: 0.05             # rpm = hover_rpm · (1 + scale · a), a in [-1, 1]
  observers: null         # {lift_tau, torque_tau, motor_tau, ...}: disturbance observers correct the RPMs (task/observers.py)
observation:
  kind: paper             # paper (raw 12-dim state) | relative | heading
  clip_position: null     # m, saturate the observed position error; null = off
  position_scale: 1.0     # the network sees scale · (clipped) position error
  integral_gain: 0.0      # 1/(m·s): > 0 appends gain · ∫(clipped error) dt, the policy's integral action
  integral_limit: 0.1     # m·s per axis, the integral's anti-windup bound
  integral_zone: null     # m: integrate only this close to the target; null: always
  action_history: 0       # append the last k actions, the newest first (for motor lag and latency)
  rate_history: 0         # append the angular velocities observed at the last k steps, the newest first (how it answered)
  previous_action: null   # the old name (true: action_history 1); warns, goes in the next release
  disturbance_tau: null   # s: > 0 appends a disturbance observer's estimate (offsets, forces); null = off
  attitude_filter_tau: null  # s: > 0 filters the observed roll, pitch, yaw (estimate noise); null = as measured
  attitude_filter_rates: false  # the filter predicts with the observed angular velocity (complementary); else a low-pass
reward:                   # R = 25 − 20·Te − 100·E + 20·S − 18·we
  constant: 25.0
  target_weight: 20.0
  exploration_weight: 100.0
  stability_weight: 20.0
  angular_rate_weight: 18.0
  yaw_weight: 1.0         # Te = ‖p_T − p‖ + yaw_weight · |ψ_T − ψ|
  exploration_away: 1.0
  exploration_inside: -0.2
  stability_bonus: 2.0
  delta_r: 0.025          # δR, m
  delta_h: 0.025          # δH, m (the authors' code)
  height_bound: start     # start: max(T_z, z_start) + δH | target: the paper's T_z + δH
  delta_p: 0.025          # Δp, m
  delta_a: 0.001          # Δa, rad²
  angular_rate_term: delta  # delta: Σ(ω_{t−1} − ω_t)² (paper) | norm: ‖ω_t‖² (authors' code)
  action_rate_weight: 0.0   # ours, not the paper's: R −= weight · Σ(a_t − a_{t−1})² (chatter costs)
