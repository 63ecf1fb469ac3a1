# The paper's task with training's departures from it, each measured (docs/design.md;
# docs/notes/results-2026-12-14.md); the reward and the stages stay the paper's. `task=paper`
# (or experiment=paper) trains the paper's own.
defaults:
  - paper
  - _self_
reward_scale: 0.01        # the learner sees R/100; ECR is logged unscaled
observation:
  kind: heading           # target-relative, in the drone's heading frame
  clip_position: 1.0      # m; at 0.3 far starts cruise in at ~0.5 m/s and settle too late (docs/notes/hover-pin-2026-12-18.md)
action:
  scale: 0.2              # ±20 % RPM around hover (the paper's stack: ±5 %)
out_of_bounds: terminate  # as truncations (bootstrapped) PPO learned to leave the region …
tilt_limit: terminate     # … and to tilt past 15°; warm-up and Ω1 keep out_of_bounds: truncate
reward:
  yaw_weight: 3.0         # Te = ‖Δp‖ + 3·|Δψ| (the paper: 1); with 1 the yaw error drifted past 2°
