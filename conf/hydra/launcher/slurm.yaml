# SLURM through Hydra's submitit launcher: quadcurr train -m hydra/launcher=slurm ...
# Set partition/account for your cluster (e.g. hydra.launcher.partition=cpu).
defaults:
  - submitit_slurm
timeout_min: 120
cpus_per_task: 2
mem_gb: 8
nodes: 1
tasks_per_node: 1
submitit_folder: ${hydra.sweep.dir}/.submitit/%j
