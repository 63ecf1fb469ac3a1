"""A training killed with SIGKILL resumes at its last checkpoint, in the same MLflow runs."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from mlflow.tracking import MlflowClient
from omegaconf import open_dict

from quadcurr.runfiles import CHECKPOINT
from quadcurr.training import stage as stage_module
from quadcurr.training.runner import train

STAGE_CAP = 24576


def _default_sigint() -> None:
    """A terminal's Ctrl-C, even when the tests run as a background job (which inherits an
    ignored SIGINT, so Python would never raise KeyboardInterrupt)."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def quadcurr(*args: str, cwd: Path) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, "-m", "quadcurr.cli", *args],
        cwd=cwd,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        preexec_fn=_default_sigint,
    )


def wait_for(path: Path, proc: subprocess.Popen, seconds: float = 240) -> None:
    """Poll until ``path`` exists (or the process ends, or time runs out)."""
    deadline = time.time() + seconds
    while not path.exists() and proc.poll() is None and time.time() < deadline:
        time.sleep(0.05)


def test_sigkill_then_resume_finishes_without_repeating_work(tmp_path: Path) -> None:
    run_dir = tmp_path / "run"
    uri = f"sqlite:///{tmp_path}/mlflow.db"
    first = quadcurr(
        "train",
        "curriculum=skip_omega2",
        "curriculum.warmup=false",
        "experiment=smoke",
        f"budget.stop.max_timesteps={STAGE_CAP}",
        "budget.checkpoint_every=4096",
        "progress=false",
        f"mlflow.tracking_uri={uri}",
        f"hydra.run.dir={run_dir}",
        cwd=tmp_path,
    )
    checkpoint = run_dir / "2_omega3" / "checkpoint.zip"
    wait_for(checkpoint, first)
    assert checkpoint.exists(), first.communicate()[0]
    os.kill(first.pid, signal.SIGKILL)
    first.wait()
    assert not (run_dir / "summary.json").exists()
    before = json.loads((run_dir / "progress.json").read_text())
    stage1_final = run_dir / "1_omega1" / "final.zip"
    stage1_mtime = stage1_final.stat().st_mtime_ns
    killed_at = before["stages"][1]["timesteps"]
    # progress.json may be one save behind the checkpoint (a kill between the two writes: the
    # test below makes that happen on purpose)
    assert 0 <= killed_at < STAGE_CAP

    second = quadcurr("train", f"resume={run_dir}", cwd=tmp_path)
    output = second.communicate(timeout=240)[0]
    assert second.returncode == 0, output
    assert "resuming stage omega3 at " in output, output  # it says where it goes on
    summary = json.loads((run_dir / "summary.json").read_text())
    assert [s["name"] for s in summary["stages"]] == ["omega1", "omega3"]
    assert stage1_final.stat().st_mtime_ns == stage1_mtime, "finished stage must not be re-run"
    for key in ("timesteps", "wall_clock_s", "stop_reason"):
        assert summary["stages"][0][key] == before["stages"][0][key], key
    assert STAGE_CAP <= summary["stages"][1]["timesteps"] < STAGE_CAP + 2048 + 32
    assert summary["mlflow_run_id"] == before["parent_run_id"]
    assert not (tmp_path / "runs").exists(), "a resume writes into the resumed run, no fresh run dir"
    assert (run_dir / "train.log").exists() and (run_dir / "ecr.png").exists()

    client = MlflowClient(uri)
    runs = client.search_runs([client.get_experiment_by_name("quadcurr").experiment_id])
    assert len(runs) == 3  # one parent, two stages: the resume reused them
    child = client.get_run(before["stages"][1]["run_id"])
    assert child.info.status == "FINISHED"
    steps = [m.step for m in client.get_metric_history(child.info.run_id, "stage_timesteps")]
    assert steps == sorted(steps), "resumed metrics continue the step axis, not restart it"


def test_a_kill_between_the_checkpoint_and_progress_json_resumes_at_the_checkpoint(composer, tmp_path: Path, monkeypatch) -> None:
    """The checkpoint is written first, progress.json after it; a kill in between leaves the
    record one save behind the learner. The resumed stage must still stop at its cap, counted
    from the learner's own step, not run one checkpoint interval past it."""
    overrides = [
        "curriculum=one_stage",
        "experiment=smoke",
        f"budget.stop.max_timesteps={STAGE_CAP}",
        "budget.checkpoint_every=4096",
        "evaluation.enabled=false",
        "progress=false",
        f"mlflow.tracking_uri=sqlite:///{tmp_path}/mlflow.db",
    ]
    real_save = stage_module.save_checkpoint

    def killed_after_the_second_checkpoint(model, path, *args) -> None:
        real_save(model, path, *args)
        if path.name == CHECKPOINT and model.num_timesteps >= 8192:
            raise RuntimeError("killed")

    monkeypatch.setattr(stage_module, "save_checkpoint", killed_after_the_second_checkpoint)
    run_dir = tmp_path / "run"
    with pytest.raises(RuntimeError, match="killed"):
        train(composer("train", overrides), run_dir)
    record = json.loads((run_dir / "progress.json").read_text())["stages"][0]
    assert 0 < record["timesteps"] < 8192  # behind the checkpoint on disk

    monkeypatch.setattr(stage_module, "save_checkpoint", real_save)
    cfg = composer("train", overrides)
    with open_dict(cfg):
        cfg.resume = str(run_dir)
    summary = train(cfg, tmp_path / "unused")
    assert STAGE_CAP <= summary["stages"][0]["timesteps"] < STAGE_CAP + 2048


def test_ctrl_c_saves_a_checkpoint_and_says_how_to_resume(tmp_path: Path) -> None:
    run_dir = tmp_path / "run"
    uri = f"sqlite:///{tmp_path}/mlflow.db"
    proc = quadcurr(
        "train",
        "curriculum=one_stage",
        "experiment=smoke",
        "budget.stop.max_timesteps=2000000",
        "budget.checkpoint_every=100000",
        "progress=false",
        f"mlflow.tracking_uri={uri}",
        f"hydra.run.dir={run_dir}",
        cwd=tmp_path,
    )
    checkpoint = run_dir / "1_omega3" / "checkpoint.zip"
    wait_for(checkpoint, proc)
    assert checkpoint.exists()
    periodic = checkpoint.stat().st_mtime_ns
    time.sleep(0.5)
    proc.send_signal(signal.SIGINT)
    output = proc.communicate(timeout=120)[0]
    assert proc.returncode == 130, output
    assert f"quadcurr train resume={run_dir}" in output
    assert checkpoint.stat().st_mtime_ns > periodic, "the interrupt saves a fresh checkpoint"
    client = MlflowClient(uri)
    runs = client.search_runs([client.get_experiment_by_name("quadcurr").experiment_id])
    assert {r.info.status for r in runs} == {"KILLED"}
