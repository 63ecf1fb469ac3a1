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
# A job that reaches its time limit, or is preempted, goes on where it stopped: SLURM sends it
# USR2 signal_delay_s before the limit, submitit requeues it, and the requeued job continues the
# run in its own folder from the last checkpoint, exactly (docs/sweeps.md).
signal_delay_s: 120
max_num_timeout: 20       # requeues after a time limit a job may take (preemptions do not count)
