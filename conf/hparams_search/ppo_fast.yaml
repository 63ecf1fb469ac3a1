# @package _global_
# A search over PPO's update settings with Hydra's Optuna sweeper:
#   quadcurr train -m hparams_search=ppo_fast [curriculum=...] [hydra.sweeper.n_trials=30]
# Each trial trains its setting once per seed in `objective.seeds` and returns the median
# samples-to-spec (a seed that never meets the spec counts as +inf): one seed's luck is as large
# as most settings' differences. The study is written to runs/optuna/<study_name>.json after
# every trial; running the same command again goes on with it (quadcurr/study.py).
defaults:
  - override /hydra/sweeper: optuna
  - override /hydra/launcher: joblib

objective:
  metric: samples_to_spec
  seeds: [0, 1, 2]
evaluation:
  enabled: false          # samples-to-spec comes from the spec checks during training

hydra:
  launcher:
    n_jobs: 2             # trials trained at once (each trains its seeds one after another)
  sweeper:
    sampler:
      _target_: optuna.samplers.TPESampler
      seed: 0
      n_startup_trials: 6 # random trials before TPE models the results
    direction: minimize
    study_name: ppo_fast
    storage:
      _target_: quadcurr.study.RecordedStudyStorage
      path: runs/optuna/${hydra.sweeper.study_name}.json
    n_trials: 24
    n_jobs: 2             # trials asked of Optuna per batch (= launcher.n_jobs)
    max_failure_rate: 1.0 # a setting that fails (say, a batch larger than the rollout) is a FAILED trial, and the search goes on
    params:
      ppo.n_epochs: choice(3, 5, 10)
      ppo.learning_rate: tag(log, interval(1e-4, 1e-3))
      ppo.batch_size: choice(4096, 8192, 16384)
      ppo.ent_coef: interval(0.0, 0.005)
      ppo.clip_range: interval(0.1, 0.3)
  sweep:
    subdir: trial${hydra.job.num}  # each trial trains its seeds in seed<k>/ below it
