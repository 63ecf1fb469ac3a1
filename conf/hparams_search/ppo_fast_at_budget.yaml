# @package _global_
# The same search, scored at a fixed training budget instead: the median over the seeds of the
# final evaluation's success rate (maximize). Fix the budget with it, e.g.
#   quadcurr train -m hparams_search=ppo_fast_at_budget budget.stop.spec=null budget.stop.max_timesteps=2_000_000
defaults:
  - ppo_fast

objective:
  metric: final_success
evaluation:
  enabled: true

hydra:
  sweeper:
    direction: maximize
    study_name: ppo_fast_at_budget
