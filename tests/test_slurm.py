"""The SLURM path for real: sweeps submitted through Hydra's submitit launcher to a one-node
SLURM cluster started on this machine (``make test-slurm``; skipped where SLURM is not
installed or the tests do not run as root, which the daemons need)."""

from __future__ import annotations

import json
import os
import re
import subprocess
from collections.abc import Iterator
from pathlib import Path

import pytest
from mlflow.tracking import MlflowClient
from slurm_cluster import PARTITION, local_cluster, missing_binaries
from sweep_runs import parent_runs, smoke_sweep

pytestmark = [
    pytest.mark.slurm,
    pytest.mark.skipif(bool(missing_binaries()), reason=f"SLURM not installed (missing {missing_binaries()}): make test-slurm"),
    pytest.mark.skipif(os.geteuid() != 0, reason="the SLURM daemons of the local cluster need root"),
]


@pytest.fixture(scope="module")
def cluster(tmp_path_factory: pytest.TempPathFactory) -> Iterator[dict[str, str]]:
    with local_cluster(tmp_path_factory.mktemp("slurm")) as env:
        yield env


def slurm_sweep(tmp_path: Path, env: dict[str, str], *overrides: str, timeout: float = 900) -> subprocess.CompletedProcess:
    return smoke_sweep(
        tmp_path,
        "hydra/launcher=slurm",
        f"hydra.launcher.partition={PARTITION}",
        "hydra.launcher.cpus_per_task=1",
        "hydra.launcher.timeout_min=10",
        "hydra.launcher.mem_gb=null",
        *overrides,
        env=env,
        timeout=timeout,
    )


def test_a_sweep_runs_as_slurm_jobs_and_reports_to_mlflow(cluster: dict[str, str], tmp_path: Path) -> None:
    result = slurm_sweep(tmp_path, cluster, "seed=0,1")
    assert result.returncode == 0, result.stderr[-3000:]
    parents = parent_runs(tmp_path)
    assert sorted(r.data.tags["seed"] for r in parents) == ["0", "1"]
    assert {r.info.status for r in parents} == {"FINISHED"}
    assert {r.data.tags["sweep"] for r in parents} == {"sweep"}
    assert sorted(r.data.tags["trial"] for r in parents) == ["0", "1"]
    for run in parents:
        job_dir = tmp_path / "sweep" / f"{run.data.tags['trial']}_three_stage_seed{run.data.tags['seed']}"
        summary = json.loads((job_dir / "summary.json").read_text())
        assert summary["mlflow_run_id"] == run.info.run_id
        assert summary["total_timesteps"] == run.data.metrics["total_timesteps"] > 0
    # each job really ran under SLURM: one task of a SLURM job array each (submitit's folders
    # are named <array job id>_<task>), whose log has the job's output
    job_folders = sorted(f for f in (tmp_path / "sweep" / ".submitit").iterdir() if re.fullmatch(r"\d+_\d+", f.name))
    assert [f.name.split("_")[1] for f in job_folders] == ["0", "1"]
    assert all("done:" in next(f.glob("*_log.out")).read_text() for f in job_folders)


def test_a_job_that_fails_on_the_cluster_is_reported_not_lost(cluster: dict[str, str], tmp_path: Path) -> None:
    # the second job's learning rate passes composition and fails the job's own check on the node
    result = slurm_sweep(tmp_path, cluster, "ppo.learning_rate=3e-4,-1")
    assert result.returncode != 0
    assert "ppo.learning_rate" in result.stderr and "must be positive" in result.stderr
    parents = parent_runs(tmp_path)
    assert sorted(r.info.status for r in parents) == ["FAILED", "FINISHED"]
    failed = next(r for r in parents if r.info.status == "FAILED")
    assert "must be positive" in failed.data.tags["error"]
    assert failed.data.tags["sweep"] == "sweep" and failed.data.tags["trial"] == "1"


def test_a_job_past_its_time_limit_is_requeued_and_finishes_as_one_run(cluster: dict[str, str], tmp_path: Path) -> None:
    """A one-minute limit on a training of over a minute: SLURM signals the job before the limit,
    submitit requeues it, and the requeued job continues its run from the last checkpoint;
    the sweep's result is that one run, finished, with one value per step."""
    result = slurm_sweep(
        tmp_path,
        cluster,
        "curriculum=one_stage",
        "budget.stop.max_timesteps=1000000",
        "budget.checkpoint_every=16384",
        "evaluation.enabled=false",
        "hydra.launcher.timeout_min=1",
        "hydra.launcher.signal_delay_s=20",
        "hydra.launcher.max_num_timeout=10",
        # one CPU gets 0.16-0.25 M samples into an allocation, and the local cluster starts the
        # requeued job about three minutes after the last: five requeues or more on a slow CPU
        timeout=1800,
    )
    assert result.returncode == 0, result.stderr[-3000:]
    (parent,) = parent_runs(tmp_path)
    assert parent.info.status == "FINISHED"
    job_dir = tmp_path / "sweep" / "0_one_stage_seed0"
    summary = json.loads((job_dir / "summary.json").read_text())
    assert summary["mlflow_run_id"] == parent.info.run_id
    assert summary["stages"][0]["timesteps"] >= 1000000
    (log,) = (tmp_path / "sweep" / ".submitit").glob("*/*_log.err")
    text = log.read_text()
    assert "this job is timed-out" in text and "continuing the unfinished run of this config" in text, text[-3000:]
    client = MlflowClient(f"sqlite:///{tmp_path}/mlflow.db")
    (child,) = client.search_runs([parent.info.experiment_id], f"tags.mlflow.parentRunId = '{parent.info.run_id}'")
    assert child.info.status == "FINISHED"
    for key in child.data.metrics:
        steps = [m.step for m in client.get_metric_history(child.info.run_id, key)]
        assert len(steps) == len(set(steps)), f"{key}: a step logged twice"
    assert max(m.step for m in client.get_metric_history(child.info.run_id, "ecr")) >= 1000000
