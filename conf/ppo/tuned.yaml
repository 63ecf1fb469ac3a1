# The same network and PPO, sized for the vectorized simulator: many envs, large batches.
defaults:
  - paper
  - _self_
# 512 drones × 32 steps: the same 16 384-sample rollout in half the policy calls (collection
# 0.16 of the loop, not 0.21; docs/notes/wide-rollouts-2026-12-18.md); with the step below it learns
# as fast as 256 × 64 (median 2.48 M samples to spec over five seeds, max 4.05 M against 5.62 M).
n_envs: 512
n_steps: 32
batch_size: 8192
bounded_mean: true      # tanh on the action mean (quadcurr/training/policy.py)
pin_hover: true         # the actor commands exactly hover at rest at the target, whatever its weights
                        # (training/policy.py; docs/notes/hover-pin-2026-12-18.md)
# A larger step, a tighter clip, a little entropy: the best setting of an Optuna search on
# curriculum=skip_omega2 (docs/notes/speed-2026-12-15.md, where it was `ppo=quick`). With today's
# three_stage it takes the median samples to spec from 3.79 M (the paper's 3e-4, 0.2, 0) to
# 2.47 M (docs/notes/searched-step-2026-12-18.md).
learning_rate: 9.627577997559938e-4
clip_range: 0.1257
ent_coef: 2.671044162657764e-3
