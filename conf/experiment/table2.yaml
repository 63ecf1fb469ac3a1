# @package _global_
# The paper's Table II and our automatic curriculum: five curricula × five seeds as one sweep, two
# jobs at a time on this machine (conf/hydra/launcher/slurm.yaml for a cluster):
#   quadcurr train experiment=table2
#   quadcurr compare sweep=<its folder under runs/sweeps/>
defaults:
  - override /hydra/launcher: joblib

progress: false
hydra:
  mode: MULTIRUN
  launcher:
    n_jobs: 2
  sweeper:
    params:
      curriculum: auto,three_stage,skip_omega2,skip_omega1,one_stage
      seed: range(5)
