"""Shared by the sweep tests: a ``experiment=smoke`` multirun of ``quadcurr train`` in a subprocess,
logging to a SQLite MLflow store in the test's folder, and the parent runs it left there."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from mlflow.tracking import MlflowClient


def smoke_sweep(
    tmp_path: Path, *overrides: str, env: dict[str, str] | None = None, timeout: float = 900
) -> subprocess.CompletedProcess:
    return subprocess.run(
        [
            sys.executable,
            "-m",
            "quadcurr.cli",
            "train",
            "-m",
            "experiment=smoke",
            "progress=false",
            f"mlflow.tracking_uri=sqlite:///{tmp_path}/mlflow.db",
            f"hydra.sweep.dir={tmp_path}/sweep",
            *overrides,
        ],
        cwd=tmp_path,
        env=env,
        capture_output=True,
        text=True,
        timeout=timeout,
    )


def parent_runs(tmp_path: Path) -> list:
    """Every training run of the sweep (a parent per job; its stages' child runs left out)."""
    client = MlflowClient(f"sqlite:///{tmp_path}/mlflow.db")
    runs = client.search_runs([client.get_experiment_by_name("quadcurr").experiment_id])
    return [r for r in runs if "mlflow.parentRunId" not in r.data.tags]
