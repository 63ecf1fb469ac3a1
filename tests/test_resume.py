"""A training killed with SIGKILL resumes at its last checkpoint, in the same MLflow runs, and
ends as the uninterrupted run does."""

from __future__ import annotations

import json
import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from mlflow.tracking import MlflowClient
from omegaconf import open_dict

from quadcurr.errors import ConfigError
from quadcurr.runfiles import CHECKPOINT
from quadcurr.training import stage as stage_module
from quadcurr.training.runner import train

STAGE_CAP = 24576
KILL_INSIDE = Path(__file__).with_name("kill_inside.py")


def _default_sigint() -> None:
    """A terminal's Ctrl-C, even when the tests run as a background job (which inherits an
    ignored SIGINT, so Python would never raise KeyboardInterrupt)."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def quadcurr(*args: str, cwd: Path, killed_inside: tuple[str, int] | None = None) -> subprocess.Popen:
    """``quadcurr <args>`` in a process of its own; ``killed_inside``: (place, n) it kills
    itself at (``tests/kill_inside.py``)."""
    runner = ["-m", "quadcurr.cli"] if killed_inside is None else [str(KILL_INSIDE), *map(str, killed_inside)]
    return subprocess.Popen(
        [sys.executable, *runner, *args],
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


def one_stage_run(tmp_path: Path, cap: int, checkpoint_every: int) -> list[str]:
    return [
        "curriculum=one_stage",
        "experiment=smoke",
        f"budget.stop.max_timesteps={cap}",
        f"budget.checkpoint_every={checkpoint_every}",
        "evaluation.enabled=false",
        "progress=false",
        f"mlflow.tracking_uri=sqlite:///{tmp_path}/mlflow.db",
    ]


def train_killed_after_a_checkpoint(composer, overrides: list[str], run_dir: Path, monkeypatch, at_step: int = 0) -> None:
    """Train until a checkpoint at ``at_step`` or later is on disk, then die before the
    progress file that follows it (an exception raised right after the checkpoint's write)."""
    real_save = stage_module.save_checkpoint

    def killed_after_the_checkpoint(model, path, *args) -> None:
        real_save(model, path, *args)
        if path.name == CHECKPOINT and model.num_timesteps >= at_step:
            raise RuntimeError("killed")

    monkeypatch.setattr(stage_module, "save_checkpoint", killed_after_the_checkpoint)
    with pytest.raises(RuntimeError, match="killed"):
        train(composer("train", overrides), run_dir)
    monkeypatch.setattr(stage_module, "save_checkpoint", real_save)


def test_a_kill_between_the_checkpoint_and_progress_json_resumes_at_the_checkpoint(composer, tmp_path: Path, monkeypatch) -> None:
    """The checkpoint is written first, progress.json after it; a kill in between leaves the
    record one save behind the learner. The resumed stage must still stop at its cap, counted
    from the learner's own step, not run one checkpoint interval past it."""
    overrides = one_stage_run(tmp_path, STAGE_CAP, 4096)
    run_dir = tmp_path / "run"
    train_killed_after_a_checkpoint(composer, overrides, run_dir, monkeypatch, at_step=8192)
    record = json.loads((run_dir / "progress.json").read_text())["stages"][0]
    assert 0 < record["timesteps"] < 8192  # behind the checkpoint on disk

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


# A small real-Crazyflie curriculum that exercises every piece of state a resume must restore:
# memory and observers, a drawn mismatch with latency and noise (the realistic spread at half),
# an automatic curriculum's checks, keep-best spec checks on two check sets.
EXACT_RUN = [
    "curriculum=crazyflie",
    "vehicle=cf21",
    "curriculum.warmup=false",
    "+curriculum.stages.omega1.enabled=false",
    "+curriculum.stages.omega2.enabled=false",
    "+curriculum.stages.onboard.enabled=false",
    "+curriculum.stages.realistic.autocurriculum.start=0.5",
    "curriculum.stages.realistic.autocurriculum.every=2048",
    "+curriculum.stages.realistic.autocurriculum.trials=16",
    "experiment=smoke",
    "budget.stop.max_timesteps=16384",
    "budget.checkpoint_every=4096",
    "budget.stop.spec={every: 4096, trials: 16, seconds: 2.0, success_rate: 1.0, keep_best: true}",
    "evaluation.enabled=false",
    "progress=false",
]
WALL_CLOCK = ("wall_clock", "samples_per_s")  # what may differ between two runs of one machine


def metric_histories(uri: str) -> dict[tuple[str, str], list[tuple[int, float]]]:
    """Every run's every metric history, by (run name, key), as (step, value) in logged order."""
    client = MlflowClient(uri)
    experiment = client.get_experiment_by_name("quadcurr")
    histories = {}
    for run in client.search_runs([experiment.experiment_id]):
        assert run.info.status == "FINISHED", run.info.run_name
        for key in run.data.metrics:
            points = client.get_metric_history(run.info.run_id, key)
            histories[(run.info.run_name, key)] = [(p.step, p.value) for p in sorted(points, key=lambda p: p.step)]
    return histories


def without_wall_clock(value):
    if isinstance(value, dict):
        return {
            k: without_wall_clock(v) for k, v in value.items() if not any(w in k for w in WALL_CLOCK) and k != "mlflow_run_id"
        }
    if isinstance(value, list):
        return [without_wall_clock(v) for v in value]
    return value


def test_a_run_killed_three_times_ends_exactly_as_the_uninterrupted_one(tmp_path: Path) -> None:
    """kill -9 inside a checkpoint write, inside a spec check and at a random moment, resumed
    after each: the same policies byte for byte, the same summary, and every MLflow metric
    with the uninterrupted run's values at the same steps, one per step."""
    reference, killed = tmp_path / "reference", tmp_path / "killed"
    uri = {run: f"sqlite:///{tmp_path}/{run.name}.db" for run in (reference, killed)}

    def train(run: Path, *extra: str, killed_inside: tuple[str, int] | None = None) -> subprocess.Popen:
        args = [*EXACT_RUN, f"mlflow.tracking_uri={uri[run]}", f"hydra.run.dir={run}"] if not extra else list(extra)
        return quadcurr("train", *args, cwd=tmp_path, killed_inside=killed_inside)

    def ends(proc: subprocess.Popen, returncode: int) -> None:
        output = proc.communicate(timeout=300)[0]
        assert proc.returncode == returncode, output

    ends(train(reference), 0)
    resume = f"resume={killed}"
    ends(train(killed, killed_inside=("checkpoint", 2)), -signal.SIGKILL)
    assert (killed / "1_omega3" / ".checkpoint.tmp.zip").exists(), "killed inside the write"
    ends(train(killed, resume, killed_inside=("spec_check", 3)), -signal.SIGKILL)
    third = train(killed, resume)
    wait_for(killed / "2_realistic" / "checkpoint.zip", third)
    time.sleep(random.Random(7).uniform(0.0, 4.0))
    third.kill()  # SIGKILL
    ends(third, -signal.SIGKILL)
    ends(train(killed, resume), 0)

    for policy in sorted(reference.glob("*/policy.npz")):
        assert (killed / policy.relative_to(reference)).read_bytes() == policy.read_bytes(), policy.parent.name
    summaries = [json.loads((run / "summary.json").read_text()) for run in (reference, killed)]
    assert without_wall_clock(summaries[1]) == without_wall_clock(summaries[0])
    expected, got = metric_histories(uri[reference]), metric_histories(uri[killed])
    assert got.keys() == expected.keys()
    for (run, key), points in expected.items():
        steps = [step for step, _ in got[(run, key)]]
        assert len(steps) == len(set(steps)), f"{run} {key}: a step logged twice"
        assert len(points) == len({step for step, _ in points}), f"{run} {key}: a step logged twice without a kill"
        if any(w in key for w in WALL_CLOCK):
            assert steps == [step for step, _ in points], (run, key)
        else:
            assert got[(run, key)] == points, (run, key)


def test_training_again_into_a_run_folder_continues_that_run_and_refuses_another(
    composer, tmp_path: Path, monkeypatch, capsys
) -> None:
    """What a requeued SLURM job does: the same command into the same folder goes on with the
    unfinished run; once it finished, answers with its summary; another config is refused."""
    overrides = one_stage_run(tmp_path, 8192, 2048)
    run_dir = tmp_path / "run"
    train_killed_after_a_checkpoint(composer, overrides, run_dir, monkeypatch)
    summary = train(composer("train", overrides), run_dir)
    err = capsys.readouterr().err
    assert "continuing the unfinished run of this config" in err and "resuming stage omega3 at " in err
    assert summary["stages"][0]["timesteps"] >= 8192
    assert train(composer("train", overrides), run_dir) == summary
    assert "holds this run, finished" in capsys.readouterr().err
    with pytest.raises(ConfigError, match=r"hydra\.run\.dir"):
        train(composer("train", [*overrides, "seed=1"]), run_dir)
