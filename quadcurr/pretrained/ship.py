"""``python -m quadcurr.pretrained.ship RUN_DIR NAME``: make a finished training run's final
policy the one shipped in the package as ``load_policy(NAME)``, with what it takes to trust it: the resolved config,
``summary.json``, provenance (seed, commit) and fresh robust evaluations on PyBullet
(30 trials, as the paper, and 1000), flown with the run's own vehicle and simulator settings."""

from __future__ import annotations

import dataclasses
import json
import shutil
import sys
from importlib.resources import files
from pathlib import Path

from omegaconf import OmegaConf

from quadcurr.config import load_environment
from quadcurr.controllers.loading import SHIPPED_BY_NAME, load_policy
from quadcurr.errors import ConfigError, PolicyLoadError
from quadcurr.evaluation.evaluator import EvaluationRequest, score_evaluation
from quadcurr.evaluation.scenarios import load_scenario
from quadcurr.provenance import git_commit
from quadcurr.runfiles import COMMIT_FILE, CONFIG_FILE, POLICY_FILE, SUMMARY_FILE
from quadcurr.tracking import TrackingSettings

EVALUATIONS = {"metrics.json": 30, "metrics_1000.json": 1000}


def ship(run_dir: Path, dest: Path, evaluations: dict[str, int] = EVALUATIONS) -> None:
    dest.mkdir(parents=True, exist_ok=True)
    shipped_at = git_commit()  # before this writes into the package, which would read as -dirty
    summary = json.loads((run_dir / SUMMARY_FILE).read_text())
    policy = load_policy(run_dir)  # fails clearly on an unfinished or broken run
    vehicle, sim, _ = load_environment(OmegaConf.load(run_dir / CONFIG_FILE))
    policy.save(dest / POLICY_FILE)
    shutil.copy(run_dir / CONFIG_FILE, dest / CONFIG_FILE)
    shutil.copy(run_dir / SUMMARY_FILE, dest / SUMMARY_FILE)
    provenance = {
        "run_dir": _shown(run_dir),
        "curriculum": summary["curriculum"],
        "seed": summary["seed"],
        "trained_at_commit": _read_commit(run_dir),
        "shipped_at_commit": shipped_at,
        "overrides": _overrides(run_dir),  # `quadcurr train <these>` composes its config.yaml
    }
    (dest / "provenance.json").write_text(json.dumps(provenance, indent=2) + "\n")
    robust = OmegaConf.load(str(files("quadcurr.conf") / "scenario" / "robust.yaml"))
    shipped = load_policy(dest / POLICY_FILE)  # evaluate the file that ships, as users load it
    pybullet = dataclasses.replace(sim, backend="pybullet")
    for name, trials in evaluations.items():
        request = EvaluationRequest(
            load_scenario(robust, "scenario", trials),
            shipped,
            None,
            vehicle,
            pybullet,
            0,
            2,
            True,
            TrackingSettings(enabled=False),
        )
        _, _, metrics = score_evaluation(request)
        (dest / name).write_text(json.dumps(metrics, indent=2) + "\n")
        print(f"{name}: {metrics['overall']['success_rate']:.1%} of {trials} met the spec")


def _shown(run_dir: Path) -> str:
    """The run directory as the repository knows it (``runs/...``), never a machine path."""
    try:
        return run_dir.resolve().relative_to(Path.cwd().resolve()).as_posix()
    except ValueError:
        return run_dir.name


def _overrides(run_dir: Path) -> list[str]:
    """The run's command-line overrides as Hydra recorded them, less Hydra's own (its folder)."""
    path = run_dir / ".hydra" / "overrides.yaml"
    recorded = OmegaConf.load(path) if path.exists() else []
    return [str(o) for o in recorded if not str(o).startswith("hydra.")]


def _read_commit(run_dir: Path) -> str | None:
    """The commit the run was trained at (its ``commit.txt``), if it recorded one."""
    path = run_dir / COMMIT_FILE
    return path.read_text().strip() if path.exists() else None


if __name__ == "__main__":
    if len(sys.argv) != 3 or sys.argv[2] not in SHIPPED_BY_NAME:
        raise SystemExit(f"usage: python -m quadcurr.pretrained.ship RUN_DIR {'|'.join(SHIPPED_BY_NAME)}")
    try:
        ship(Path(sys.argv[1]), SHIPPED_BY_NAME[sys.argv[2]].parent)
    except (ConfigError, PolicyLoadError) as exc:
        raise SystemExit(f"ship: {exc}") from None
