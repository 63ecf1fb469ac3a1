"""The layout of a training run directory, in one place: every module that writes or reads a
run (the trainer, ``load_policy``, the evaluator, ``ship``) takes its names from here."""

from __future__ import annotations

from pathlib import Path

CONFIG_FILE = "config.yaml"  # the resolved config the run was started with
PROGRESS_FILE = "progress.json"  # what is done; rewritten atomically at every checkpoint
SUMMARY_FILE = "summary.json"  # written when the curriculum ends
COMMIT_FILE = "commit.txt"  # the git commit of the code that trained it
ECR_FIGURE = "ecr.png"
EVALUATION_DIR = "evaluation"  # the final evaluation, as ``quadcurr evaluate`` writes it

CHECKPOINT = "checkpoint.zip"  # a stage's periodic checkpoint while it runs
BEST = "best.zip"  # the best-scoring policy of a stage's spec checks, while it runs
FINAL = "final.zip"  # the learner a stage hands on
POLICY_FILE = "policy.npz"  # the deployable actor beside every final.zip


def stage_folder(index: int, name: str) -> str:
    """The folder of the stage at 0-based ``index`` of a curriculum: ``2_omega1``."""
    return f"{index + 1}_{name}"


def relative_to_run(path: Path, run_dir: Path) -> str:
    """``path`` as written into a run's summary: relative to the run directory, so the run
    can be moved or copied to another machine and still name its own files."""
    return path.resolve().relative_to(run_dir.resolve()).as_posix()
