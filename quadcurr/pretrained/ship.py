"""``python -m quadcurr.pretrained.ship RUN_DIR``: make a finished training run's final policy
the one shipped in the package, with what it takes to trust it: the resolved config,
``summary.json``, provenance (seed, commit) and fresh robust evaluations on PyBullet
(30 trials, as the paper, and 1000)."""

from __future__ import annotations

import json
import shutil
import sys
from pathlib import Path

from quadcurr.controllers.loading import POLICY_FILE, SHIPPED_POLICY, load_policy
from quadcurr.evaluation.evaluator import EvaluationRequest, score_evaluation
from quadcurr.evaluation.scenarios import load_scenario
from quadcurr.provenance import git_commit
from quadcurr.sim import SimSettings
from quadcurr.training.runner import COMMIT_FILE
from quadcurr.training.settings import TrackingSettings
from quadcurr.vehicle import Vehicle

HERE = SHIPPED_POLICY.parent
EVALUATIONS = {"metrics.json": 30, "metrics_1000.json": 1000}


def ship(run_dir: Path, dest: Path = HERE, evaluations: dict[str, int] = EVALUATIONS) -> None:
    shipped_at = git_commit()  # before this writes into the package, which would read as -dirty
    summary = json.loads((run_dir / "summary.json").read_text())
    policy = load_policy(run_dir)  # fails clearly on an unfinished or broken run
    policy.save(dest / POLICY_FILE)
    shutil.copy(run_dir / "config.yaml", dest / "config.yaml")
    shutil.copy(run_dir / "summary.json", dest / "summary.json")
    provenance = {"run_dir": str(run_dir), "curriculum": summary["curriculum"], "seed": summary["seed"],
                  "trained_at_commit": _read_commit(run_dir), "shipped_at_commit": shipped_at}  # fmt: skip
    (dest / "provenance.json").write_text(json.dumps(provenance, indent=2) + "\n")
    from importlib.resources import files

    from omegaconf import OmegaConf

    robust = OmegaConf.load(str(files("quadcurr.conf") / "scenario" / "robust.yaml"))
    shipped = load_policy(dest / POLICY_FILE)  # evaluate the file that ships, as users load it
    for name, trials in evaluations.items():
        request = EvaluationRequest(
            load_scenario(robust, "scenario", trials), shipped, None, Vehicle(), SimSettings(backend="pybullet"),
            0, 2, True, TrackingSettings(enabled=False),
        )  # fmt: skip
        _, _, metrics = score_evaluation(request)
        (dest / name).write_text(json.dumps(metrics, indent=2) + "\n")
        print(f"{name}: {metrics['overall']['success_rate']:.1%} of {trials} met the spec")


def _read_commit(run_dir: Path) -> str | None:
    """The commit the run was trained at (its ``commit.txt``), if it recorded one."""
    path = run_dir / COMMIT_FILE
    return path.read_text().strip() if path.exists() else None


if __name__ == "__main__":
    if len(sys.argv) != 2:
        raise SystemExit("usage: python -m quadcurr.pretrained.ship RUN_DIR")
    ship(Path(sys.argv[1]))
