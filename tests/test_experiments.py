"""Whole-run presets (conf/experiment/): each composes what it says and runs, at smoke size."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

from quadcurr.training.curriculum import load_plan

SMOKE_PPO = ["ppo.n_envs=32", "ppo.n_steps=64", "ppo.batch_size=1024"]


def train(tmp_path: Path, *overrides: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "quadcurr.cli", "train", "progress=false", "evaluation.enabled=false", *overrides],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=600,
    )


def test_the_paper_preset_is_the_papers_task_ppo_stop_rule_and_fixed_omega2(composer, tmp_path: Path) -> None:
    plan = load_plan(composer("train", ["experiment=paper"]))
    assert [s.name for s in plan.stages] == ["omega1", "omega2", "omega3"]  # no warm-up
    assert all(s.auto is None for s in plan.stages)  # Ω2 fixed from the start
    omega3 = plan.stages[-1]
    assert omega3.task.observation.kind == "paper" and omega3.task.action.scale == 0.05 and omega3.task.reward_scale == 1.0
    assert omega3.task.reward.yaw_weight == 1.0 and omega3.stop.plateau is not None and omega3.stop.spec is None
    assert omega3.ppo.learning_rate == 3e-4 and omega3.ppo.n_envs == 4 and not omega3.ppo.pin_hover
    small = ["budget.stop.max_timesteps=2048", "budget.stop.min_timesteps=0", "ppo.n_steps=256", "ppo.batch_size=256"]
    result = train(tmp_path, "experiment=paper", *small, "mlflow.enabled=false", f"hydra.run.dir={tmp_path}/run")
    assert result.returncode == 0, result.stderr[-2000:]
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert [s["timesteps"] for s in summary["stages"]] == [2048, 2048, 2048]


def test_the_distill_preset_imitates_on_the_realistic_spread_on_cf21(composer) -> None:
    plan = load_plan(composer("train", ["experiment=crazyflie_distill"]))
    assert plan.vehicle.name == "cf21"
    assert [s.name for s in plan.stages] == ["warmup", "omega1", "omega2", "omega3", "distill"]
    assert [s.distill is not None for s in plan.stages] == [False] * 4 + [True]
    last = plan.stages[-1]
    assert last.dynamics.name == "realistic" and [name for name, _ in last.check_dynamics] == ["model", "realistic"]


def test_the_crazyflie_preset_trains_curriculum_crazyflie_on_cf21(composer, tmp_path: Path) -> None:
    plan = load_plan(composer("train", ["experiment=crazyflie"]))
    assert plan.vehicle.name == "cf21"
    assert [s.name for s in plan.stages] == ["warmup", "omega1", "omega2", "omega3", "onboard", "realistic"]
    caps = [f"curriculum.stages.{name}.stop.max_timesteps=2048" for name in ("omega2", "onboard", "realistic")]
    checks = "budget.stop.spec={every: 2048, trials: 8, seconds: 2.0, success_rate: 0.98, keep_best: true}"  # its sets need them
    result = train(
        tmp_path,
        "experiment=crazyflie",
        "budget=smoke",
        checks,
        *SMOKE_PPO,
        *caps,
        "mlflow.enabled=false",
        f"hydra.run.dir={tmp_path}/run",
    )
    assert result.returncode == 0, result.stderr[-2000:]
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert [s["name"] for s in summary["stages"]] == ["warmup", "omega1", "omega2", "omega3", "onboard", "realistic"]


def test_the_table2_preset_is_a_sweep_of_the_curricula_over_seeds(tmp_path: Path) -> None:
    """Without -m: the preset itself is a multirun; narrowed here to one job."""
    result = train(
        tmp_path,
        "experiment=table2",
        "budget=smoke",
        *SMOKE_PPO,
        "hydra.sweeper.params.curriculum=one_stage",
        "hydra.sweeper.params.seed=0",
        f"hydra.sweep.dir={tmp_path}/sweep",
        f"mlflow.tracking_uri=sqlite:///{tmp_path}/mlflow.db",
    )
    assert result.returncode == 0, result.stderr[-2000:]
    jobs = sorted(p.name for p in (tmp_path / "sweep").iterdir() if p.is_dir())
    assert jobs == ["0_one_stage_seed0"]
    assert (tmp_path / "sweep" / jobs[0] / "summary.json").exists()
