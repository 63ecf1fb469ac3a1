# ppo=fast with the best setting of an Optuna search on curriculum=skip_omega2
# (docs/speed-2026-12-15.md): a larger step, a tighter clip, a little entropy. With
# curriculum=skip_omega2 it met the spec on 4 of 5 seeds, median 4.46 M samples (skip_omega2 at
# ppo=fast: 6.82 M); the fifth seed's Ω3 collapsed. Experimental: not the default.
defaults:
  - fast
  - _self_
learning_rate: 9.627577997559938e-4
clip_range: 0.1257
ent_coef: 2.671044162657764e-3
