# The same network and PPO, sized for the vectorized simulator: many envs, large batches.
defaults:
  - paper
  - _self_
n_envs: 256
n_steps: 64
batch_size: 8192
bounded_mean: true      # tanh on the action mean (quadcurr/training/policy.py)
pin_hover: true         # the actor commands exactly hover at rest at the target, whatever its weights
                        # (training/policy.py; docs/hover-pin-2026-12-18.md)
