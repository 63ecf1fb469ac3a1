"""Sweeps through Hydra's launchers: each job its own MLflow parent run, tagged with the sweep."""

from __future__ import annotations

from pathlib import Path

import pytest
from sweep_runs import parent_runs, smoke_sweep


def sweep(tmp_path: Path, launcher: str) -> list:
    result = smoke_sweep(tmp_path, "curriculum=one_stage,skip_omega2", f"hydra/launcher={launcher}")
    assert result.returncode == 0, result.stderr[-3000:]
    return parent_runs(tmp_path)


def test_joblib_sweep_runs_jobs_in_parallel_processes(tmp_path: Path) -> None:
    parents = sweep(tmp_path, "joblib")
    assert sorted(r.data.tags["curriculum"] for r in parents) == ["one_stage", "skip_omega2"]
    assert {r.data.tags["sweep"] for r in parents} == {"sweep"}
    assert all(
        (tmp_path / "sweep" / f"{r.data.tags['trial']}_{r.data.tags['curriculum']}_seed0" / "summary.json").exists()
        for r in parents
    )


@pytest.mark.slow
def test_submitit_local_sweep(tmp_path: Path) -> None:
    parents = sweep(tmp_path, "submitit_local")
    assert sorted(r.data.tags["curriculum"] for r in parents) == ["one_stage", "skip_omega2"]


def test_slurm_launcher_config_composes(composer) -> None:
    from hydra import compose

    cfg = compose("train", overrides=["hydra/launcher=slurm"], return_hydra_config=True)
    assert cfg.hydra.launcher._target_.endswith("SlurmLauncher")
    assert cfg.hydra.launcher.cpus_per_task == 2
