# quadcurr compare: Table II and ECR curves over the training runs in MLflow.
experiment: quadcurr
sweep: null           # only the jobs of this sweep (its `sweep` tag, e.g. 2026-12-14_17-30-00)
curricula: []         # only these curricula; empty: all
filter: null          # an extra MLflow filter, e.g. "tags.seed != '3'"
finished_only: true   # skip runs still running, failed or killed
group_by: curriculum  # curriculum | trial: a row per sweep trial (an Optuna search's settings over their seeds)
mlflow:
  tracking_uri: null  # null: sqlite:///mlflow.db here

hydra:
  job:
    chdir: false
  run:
    dir: runs/compare/${now:%Y-%m-%d_%H-%M-%S-%f}
