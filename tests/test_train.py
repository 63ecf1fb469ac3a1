"""Curriculum training end to end: outputs, MLflow runs, handoff, stop rules, bad configs."""

from __future__ import annotations

import copy
import json
from pathlib import Path

import numpy as np
import pytest
import torch
from omegaconf import DictConfig, open_dict
from stable_baselines3 import PPO

from quadcurr.errors import ConfigError
from quadcurr.training import stage as stage_module
from quadcurr.training.curriculum import load_plan
from quadcurr.training.runner import train
from quadcurr.training.stage import plateau_reached

CURRICULA = ["three_stage", "one_stage", "skip_omega1", "skip_omega2", "auto", "sim2real", "crazyflie", "crazyflie_distill"]
SPEC = "+budget.stop.spec={every:2048,trials:4,seconds:8.0,success_rate:1.0,keep_best:true}"
# a spec check, and check sets for it: the model and slow motors
CHECK_SETS = (
    "+dynamics@curriculum.stages.omega3.check_dynamics.model=nominal",
    "+dynamics@curriculum.stages.omega3.check_dynamics.slow=slow_motors",
)


def smoke_cfg(composer, tmp_path: Path, *overrides: str) -> DictConfig:
    return composer(
        "train",
        ["experiment=smoke", "progress=false", f"mlflow.tracking_uri=sqlite:///{tmp_path}/mlflow.db", *overrides],
    )


def omega1_omega3_cfg(composer, tmp_path: Path, *overrides: str) -> DictConfig:
    """Two short stages (Ω1, then Ω3 from its policy), nothing logged to MLflow."""
    return smoke_cfg(composer, tmp_path, "curriculum=skip_omega2", "curriculum.warmup=false", "mlflow.enabled=false", *overrides)


def mlflow_runs(tmp_path: Path) -> list:
    from mlflow.tracking import MlflowClient

    client = MlflowClient(f"sqlite:///{tmp_path}/mlflow.db")
    experiment = client.get_experiment_by_name("quadcurr")
    return [] if experiment is None else client.search_runs([experiment.experiment_id])


@pytest.mark.parametrize("curriculum", CURRICULA)
def test_every_curriculum_composes_and_validates(composer, curriculum: str) -> None:
    plan = load_plan(composer("train", [f"curriculum={curriculum}"]))
    assert plan.curriculum == curriculum
    assert plan.stages[-1].domain.linear_velocity == (-1.0, 1.0)  # every curriculum ends in Ω3


def test_a_curriculums_own_settings_reach_every_stage_and_a_stages_own_win_over_them(composer) -> None:
    plan = load_plan(
        composer(
            "train",
            [
                "curriculum=skip_omega2",
                "+curriculum.ppo.learning_rate=1e-4",
                "+curriculum.task.observation.clip_position=0.7",
                "+curriculum.stages.omega3.ppo.learning_rate=5e-5",
            ],
        )
    )
    assert [s.ppo.learning_rate for s in plan.stages] == [1e-4, 1e-4, 5e-5]
    assert [s.task.observation.clip_position for s in plan.stages] == [0.7, 0.7, 0.7]
    assert [s.task.out_of_bounds for s in plan.stages] == ["truncate", "truncate", "terminate"]  # the rest as before


def test_paper_ppo_matches_table_one(composer) -> None:
    ppo = load_plan(composer("train", ["ppo=paper"])).stages[0].ppo
    assert (ppo.n_envs, ppo.batch_size, ppo.n_epochs, ppo.learning_rate, ppo.gamma) == (4, 128, 10, 3e-4, 0.99)
    assert ppo.actor == ppo.critic == (64, 64) and ppo.activation == "tanh"
    assert not ppo.bounded_mean and not ppo.pin_hover  # SB3's stock policy, as the paper's (the default pins)


def test_smoke_curriculum_leaves_summary_checkpoints_and_mlflow_runs(composer, tmp_path: Path) -> None:
    run_dir = tmp_path / "run"
    summary = train(smoke_cfg(composer, tmp_path), run_dir, {"curriculum": "three_stage"})
    on_disk = json.loads((run_dir / "summary.json").read_text())
    assert on_disk == summary
    assert set(summary) == {
        "curriculum",
        "seed",
        "stages",
        "total_timesteps",
        "total_wall_clock_s",
        "time_to_spec",
        "mlflow_run_id",
        "policy",
        "final_evaluation",
    }
    assert summary["time_to_spec"] is None  # smoke has no spec check
    assert summary["final_evaluation"]["scenario"] == "robust" and summary["final_evaluation"]["trials"] == 30
    assert 0.0 <= summary["final_evaluation"]["success_rate"] <= 1.0
    assert [s["name"] for s in summary["stages"]] == ["warmup", "omega1", "omega2", "omega3"]
    for index, stage in enumerate(summary["stages"], start=1):
        assert stage["timesteps"] >= 4096 and stage["wall_clock_s"] > 0
        assert stage["stop_reason"] == "max_timesteps" and np.isfinite(stage["final_ecr"])
        assert stage["attempts"] == 1  # smoke has no spec check, so nothing to start over for
        assert (run_dir / f"{index}_{stage['name']}" / "final.zip").exists()
    assert summary["total_timesteps"] == sum(s["timesteps"] for s in summary["stages"])
    assert summary["policy"] == "4_omega3/final.zip"  # relative: the run can move
    assert json.loads((run_dir / "evaluation" / "metrics.json").read_text())["overall"]["trials"] == 30
    assert (run_dir / "config.yaml").read_text().count("omega3") >= 1

    runs = mlflow_runs(tmp_path)
    parents = [r for r in runs if "mlflow.parentRunId" not in r.data.tags]
    children = [r for r in runs if r.data.tags.get("mlflow.parentRunId") == summary["mlflow_run_id"]]
    assert len(parents) == 1 and parents[0].info.run_id == summary["mlflow_run_id"]
    assert sorted(r.data.tags["stage"] for r in children) == ["omega1", "omega2", "omega3", "warmup"]
    assert 0 <= parents[0].data.metrics["robust/overall/success_rate"] <= 1
    assert parents[0].data.metrics["omega1/attempts"] == 1 and parents[0].data.metrics["omega1/timesteps"] >= 4096
    assert parents[0].data.params["curriculum.name"] == "three_stage"
    from mlflow.tracking import MlflowClient

    client = MlflowClient(f"sqlite:///{tmp_path}/mlflow.db")
    last_step = -1
    for child in sorted(children, key=lambda r: int(r.data.tags["stage_index"])):
        steps = [m.step for m in client.get_metric_history(child.info.run_id, "ecr")]
        assert steps and steps == sorted(steps) and steps[0] > last_step
        last_step = steps[-1]
        assert child.info.status == "FINISHED" and child.data.tags["attempts"] == "1"


def test_next_stage_starts_from_previous_final_policy(composer, tmp_path: Path, monkeypatch) -> None:
    loaded: list[dict] = []
    original = stage_module.load_ppo

    def recording_load(path, env, settings, seed, observation):
        model = original(path, env, settings, seed, observation)
        loaded.append(
            {
                "path": Path(path),
                "params": {k: v.clone() for k, v in model.policy.state_dict().items()},
                "optimizer": copy.deepcopy(model.policy.optimizer.state_dict()),
                "num_timesteps": model.num_timesteps,
            }
        )
        return model

    monkeypatch.setattr(stage_module, "load_ppo", recording_load)
    run_dir = tmp_path / "run"
    train(omega1_omega3_cfg(composer, tmp_path), run_dir)
    assert len(loaded) == 1 and loaded[0]["path"] == run_dir / "1_omega1" / "final.zip"
    stage1 = PPO.load(run_dir / "1_omega1" / "final.zip", device="cpu")
    for key, value in stage1.policy.state_dict().items():
        assert torch.equal(loaded[0]["params"][key], value), key
    saved_optimizer = stage1.policy.optimizer.state_dict()["state"]
    assert saved_optimizer, "Adam moments must travel with the policy"
    for key, moments in saved_optimizer.items():
        assert torch.equal(loaded[0]["optimizer"]["state"][key]["exp_avg"], moments["exp_avg"])
    assert loaded[0]["num_timesteps"] == stage1.num_timesteps


def test_a_later_stage_may_observe_more_memory(composer, tmp_path: Path) -> None:
    """Ω3 adds the previous action to what Ω1 saw: Ω1's policy is widened into it."""
    run_dir = tmp_path / "run"
    train(omega1_omega3_cfg(composer, tmp_path, "+curriculum.stages.omega3.task.observation.action_history=1"), run_dir)
    widths = {}
    for stage in ("1_omega1", "2_omega3"):
        weights = PPO.load(run_dir / stage / "final.zip", device="cpu").policy.state_dict()
        widths[stage] = weights["mlp_extractor.policy_net.0.weight"].shape[1]
    assert widths == {"1_omega1": 13, "2_omega3": 17}


@pytest.mark.parametrize(
    ("override", "key"),
    [
        ("~curriculum.stages", "curriculum.stages"),
        ("+curriculum.stages.omega1.bogus=1", "curriculum.stages.omega1.bogus"),
        ("curriculum.stages.omega2.domain.position.radius=-2", "curriculum.stages.omega2.domain.position.radius"),
        ("ppo.batch_size=1000000", "curriculum.stages.warmup.ppo.batch_size"),
        ("budget.stop.min_timesteps=99999999", "curriculum.stages.warmup.stop.min_timesteps"),
        ("curriculum.warmup=maybe", "curriculum.stages.warmup.enabled"),
        ("evaluation.scenario.trials=0", "evaluation.scenario.trials"),
        ("+foo=1", "foo"),
        ("+evaluation.foo=1", "evaluation.foo"),
        ("+budget.foo=1", "budget.foo"),
        ("+curriculum.foo=1", "curriculum.foo"),
        ("evaluation.workers=0", "evaluation.workers"),
        ("budget.checkpoint_every=0", "budget.checkpoint_every"),
        ("+curriculum.stages.omega3.ppo.activation=relu", "curriculum.stages.omega3.ppo.activation"),
        ("evaluation.scenario.seconds=0.5", "evaluation.scenario.seconds"),
        ("sim.backend=pybullet", "sim.backend"),
        ("+curriculum.stages.omega3.task.observation.kind=paper", "curriculum.stages.omega3.task.observation"),
        ("+curriculum.stages.omega1.task.observation.action_history=1", "curriculum.stages.omega2.task.observation"),
        ("curriculum.stages.omega1.stop.attempts=0", "curriculum.stages.omega1.stop.attempts"),
        ("task.observation.position_scale=0", "task.observation.position_scale"),
        ("objective.metric=speed", "objective.metric"),
        ("objective.seeds=[0,0]", "objective.seeds"),
        ("objective.seeds=[]", "objective.seeds"),
        ("objective.metric=final_success evaluation.enabled=false", "objective.metric"),
        ("curriculum=sim2real", "curriculum.stages.omega3_noisy.check_dynamics"),  # (experiment=smoke: no spec check)
        (
            f"curriculum=one_stage {SPEC} {CHECK_SETS[1]} curriculum.stages.omega3.check_dynamics.slow.motor_tau_up_s=-1",
            "curriculum.stages.omega3.check_dynamics.slow.motor_tau_up_s",
        ),
        (
            f"curriculum=one_stage {SPEC} {CHECK_SETS[1]} curriculum.stages.omega3.check_dynamics.slow.latency_s=5",
            "curriculum.stages.omega3.check_dynamics.slow.latency_s",
        ),
        (f"curriculum=one_stage {SPEC} +curriculum.stages.omega3.check_dynamics={{}}", "curriculum.stages.omega3.check_dynamics"),
    ],
)
def test_bad_training_configs_fail_before_anything_is_written(composer, tmp_path: Path, override: str, key: str) -> None:
    with pytest.raises(ConfigError) as info:
        train(smoke_cfg(composer, tmp_path, *override.split()), tmp_path / "run")
    assert info.value.key == key
    assert not (tmp_path / "run").exists()
    assert not (tmp_path / "mlflow.db").exists()


def test_resume_needs_a_run_directory(composer, tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match="resume"):
        train(smoke_cfg(composer, tmp_path, f"resume={tmp_path}"), tmp_path / "run")


def test_plateau_rule() -> None:
    flat = [(t, 100.0 + (t % 3)) for t in range(0, 2_000_001, 100_000)]
    assert plateau_reached(flat, window=1_000_000, tolerance=0.05)
    rising = [(t, 100.0 + t / 10_000) for t in range(0, 2_000_001, 100_000)]
    assert not plateau_reached(rising, window=1_000_000, tolerance=0.05)
    short = flat[:5]  # spans only 400k steps
    assert not plateau_reached(short, window=1_000_000, tolerance=0.05)


def test_plateau_stops_a_stage_early(composer, tmp_path: Path) -> None:
    cfg = smoke_cfg(
        composer,
        tmp_path,
        "curriculum=one_stage",
        "mlflow.enabled=false",
        "budget.stop.max_timesteps=60000",
        "+budget.stop.plateau={window: 4000, tolerance: 10.0}",
    )
    summary = train(cfg, tmp_path / "run")
    assert summary["stages"][0]["stop_reason"] == "ecr_plateau"
    assert summary["stages"][0]["timesteps"] < 60000


def test_short_real_training_raises_the_ecr(composer, tmp_path: Path) -> None:
    """Ω1 from scratch on the vector simulator, one attempt of 300k steps of ppo=tuned: far
    above the untrained policy (with the searched step the ECR passes 1500 at ~230k)."""
    cfg = composer(
        "train",
        [
            "curriculum=skip_omega2",
            "curriculum.warmup=false",
            "~curriculum.stages.omega3",
            "progress=false",
            "mlflow.enabled=false",
            "evaluation.enabled=false",
            "curriculum.stages.omega1.stop.max_timesteps=300000",
            "curriculum.stages.omega1.stop.attempts=1",
            "budget.checkpoint_every=1000000",
        ],
    )
    train(cfg, tmp_path / "run")
    progress = json.loads((tmp_path / "run" / "progress.json").read_text())
    history = progress["stages"][0]["ecr_history"]
    untrained, trained = history[0][1], np.mean([ecr for _, ecr in history[-3:]])
    assert trained > 1500 and trained > 5 * untrained, (untrained, trained)


def scripted_spec(monkeypatch, scores: list[float], seen: list | None = None) -> None:
    """Replace the spec evaluation by a script of success rates (then 0 for ever); ``seen``
    collects the weights of every policy evaluated."""

    script = iter(scores)

    def scripted(plan, stage, policy):  # type: ignore[no-untyped-def]
        if seen is not None:
            seen.append([w.copy() for w in policy.weights])
        return {"eval/success_rate": next(script, 0.0), "eval/pos_error_m_median": 0.1, "eval/yaw_error_deg_median": 1.0}

    monkeypatch.setattr(stage_module, "spec_success_rate", scripted)


def test_a_stage_hands_on_its_best_evaluated_policy(composer, tmp_path: Path, monkeypatch) -> None:
    """keep_best: the final checkpoint is the policy that scored best, not the last one."""
    from quadcurr.controllers.loading import load_policy

    seen: list[list[np.ndarray]] = []
    scripted_spec(monkeypatch, [0.2, 0.9, 0.3, 0.1], seen)
    cfg = smoke_cfg(
        composer,
        tmp_path,
        "curriculum=one_stage",
        "mlflow.enabled=false",
        "evaluation.enabled=false",
        "budget.stop.max_timesteps=8192",
        "+budget.stop.spec={every:2048,trials:4,seconds:8.0,success_rate:1.0,keep_best:true}",
    )
    train(cfg, tmp_path / "run")
    assert len(seen) >= 4
    final = load_policy(tmp_path / "run" / "1_omega3" / "final.zip")
    for expected, got in zip(seen[1], final.weights):
        np.testing.assert_array_equal(expected, got)
    assert not any(np.array_equal(seen[1][0], later[0]) for later in seen[2:]), "training went on after the best"
    progress = json.loads((tmp_path / "run" / "progress.json").read_text())
    assert progress["stages"][0]["best_score"][0] == 0.9


def test_the_spec_check_flies_each_check_set_and_keeps_the_best_worst_case(composer, tmp_path: Path, monkeypatch) -> None:
    """With check sets, each check flies the stage's domain once per set (not the training
    draws) and scores the worst set: keep-best hands on the second policy (worst 0.5), not
    the third, which the model alone would have picked (0.99)."""
    from quadcurr.controllers.loading import load_policy

    slow = [0.1, 0.5, 0.2, 0.3, 0.3]  # the start, three periodic checks, the end
    scores = {"nominal": iter([0.95, 0.6, 0.99, 0.9, 0.9]), "slow_motors": iter(slow)}
    seen: list[list[np.ndarray]] = []
    flown: list = []

    def scripted(plan, stage, policy, at=None):  # type: ignore[no-untyped-def]
        flown.append(at)
        if at[1].name == "nominal":
            seen.append([w.copy() for w in policy.weights])
        return {
            "eval/success_rate": next(scores[at[1].name], 0.0),
            "eval/pos_error_m_median": 0.1,
            "eval/yaw_error_deg_median": 1.0,
        }

    monkeypatch.setattr(stage_module, "spec_success_rate", scripted)
    cfg = smoke_cfg(
        composer,
        tmp_path,
        "curriculum=one_stage",
        "evaluation.enabled=false",
        "budget.stop.max_timesteps=6144",
        SPEC,
        *CHECK_SETS,
    )
    train(cfg, tmp_path / "run")
    stage = load_plan(cfg).stages[0]
    assert [(d, n) for d, _, n in flown] == [(stage.domain, 4)] * 10
    assert [dynamics.motor_tau_up_s for _, dynamics, _ in flown] == [None, (0.1, 0.1)] * 5  # None: the vehicle's own
    final = load_policy(tmp_path / "run" / "1_omega3" / "final.zip")
    for expected, got in zip(seen[1], final.weights):
        np.testing.assert_array_equal(expected, got)
    progress = json.loads((tmp_path / "run" / "progress.json").read_text())
    assert progress["stages"][0]["best_score"][0] == 0.5
    from mlflow.tracking import MlflowClient

    child = next(r for r in mlflow_runs(tmp_path) if r.data.tags.get("mlflow.parentRunId"))
    history = MlflowClient(f"sqlite:///{tmp_path}/mlflow.db").get_metric_history(child.info.run_id, "eval/slow/success_rate")
    # the end's check is at the cap, the last periodic check's step: it decides, but MLflow keeps
    # one value per step (the periodic one)
    assert [m.value for m in history] == slow[:-1]
    assert [m.step for m in history] == [0, 2048, 4096, 6144]


def test_time_to_spec_counts_every_stage_until_the_last_first_met_its_check(composer, tmp_path: Path, monkeypatch) -> None:
    """skip_omega2: warm-up and Ω1 meet their checks at their first (2048 samples), Ω3 at its
    second; the target domain met the spec after both earlier stages and 4096 samples of Ω3."""
    from mlflow.tracking import MlflowClient

    from quadcurr.reports.collect import RunFilter, collect

    scripted_spec(monkeypatch, [0.9, 0.9, 0.2, 0.9])
    cfg = smoke_cfg(
        composer,
        tmp_path,
        "curriculum=skip_omega2",
        "evaluation.enabled=false",
        "budget.stop.max_timesteps=8192",
        "+budget.stop.spec={every:2048,trials:4,seconds:8.0,success_rate:0.8,keep_best:false}",
    )
    summary = train(cfg, tmp_path / "run", {"curriculum": "skip_omega2", "seed": "0"})
    assert [s["spec_met_at_timesteps"] for s in summary["stages"]] == [2048, 2048, 4096]
    reached = summary["time_to_spec"]
    before = sum(s["timesteps"] for s in summary["stages"][:2])  # (a stage ends one vector step after its check)
    assert reached["samples"] == before + 4096 < summary["total_timesteps"]
    assert sum(s["wall_clock_s"] for s in summary["stages"][:2]) < reached["wall_clock_s"] <= summary["total_wall_clock_s"]
    runs = collect(MlflowClient(f"sqlite:///{tmp_path}/mlflow.db"), RunFilter()).runs
    assert runs["samples_to_spec"].tolist() == [reached["samples"]]
    assert runs["wall_clock_to_spec_s"].tolist() == [reached["wall_clock_s"]]


def recorded_loads(monkeypatch) -> list[tuple[Path, int, int]]:
    """Every checkpoint the runner loads: (path, seed, the learner's timesteps once set up)."""
    loads: list[list] = []
    original_load, original_learn = stage_module.load_ppo, PPO.learn

    def recording_load(path, env, settings, seed, observation):  # type: ignore[no-untyped-def]
        loads.append([Path(path), seed, None])
        return original_load(path, env, settings, seed, observation)

    def recording_learn(self, *args, **kwargs):  # type: ignore[no-untyped-def]
        loads[-1][2] = self.num_timesteps
        return original_learn(self, *args, **kwargs)

    monkeypatch.setattr(stage_module, "load_ppo", recording_load)
    monkeypatch.setattr(PPO, "learn", recording_learn)
    return loads  # type: ignore[return-value]


def spec_cfg(composer, tmp_path: Path, first_policy: Path, *overrides: str) -> DictConfig:
    return smoke_cfg(
        composer,
        tmp_path,
        "curriculum=one_stage",
        "mlflow.enabled=false",
        "evaluation.enabled=false",
        f"init_from={first_policy}",
        "+budget.stop.spec={every:2048,trials:4,seconds:8.0,success_rate:1.0,keep_best:true}",
        *overrides,
    )


@pytest.fixture
def first_policy(composer, tmp_path: Path) -> Path:
    train(
        smoke_cfg(composer, tmp_path, "curriculum=one_stage", "mlflow.enabled=false", "evaluation.enabled=false"),
        tmp_path / "first",
    )
    return tmp_path / "first" / "1_omega3" / "final.zip"


# Spec checks per attempt of 4096 steps: at its start (attempt 1 only), at 2048, at 4096, and the last policy.
@pytest.mark.parametrize(
    ("scores", "attempts", "stop_reason"),
    [
        ([], 3, "max_timesteps"),  # never met: every attempt is used
        ([0, 0, 0, 1.0], 1, "max_timesteps"),  # the last policy met it: no new attempt
        ([0, 0, 0, 0, 1.0], 2, "spec_reached"),  # the second attempt met it at its first check
    ],
)
def test_a_stage_that_fails_its_spec_starts_over_from_its_first_policy(
    composer,
    tmp_path: Path,
    monkeypatch,
    first_policy: Path,
    scores: list[float],
    attempts: int,
    stop_reason: str,
) -> None:
    scripted_spec(monkeypatch, scores)
    loads = recorded_loads(monkeypatch)
    summary = train(spec_cfg(composer, tmp_path, first_policy, "+budget.stop.attempts=3"), tmp_path / "run")
    stage = summary["stages"][0]
    assert (stage["attempts"], stage["stop_reason"]) == (attempts, stop_reason)
    assert [(path, seed) for path, seed, _ in loads] == [(first_policy, 100 * a) for a in range(attempts)]
    # every attempt's samples count, and the step count runs on across attempts
    # (a stop rule acts at a rollout's end; SB3 steps the 32 envs once more before it sees it)
    spent = 4096 * (attempts - 1) + (2048 + 32 if stop_reason == "spec_reached" else 4096)
    assert stage["timesteps"] == summary["total_timesteps"] == spent
    assert [start for _, _, start in loads] == [4096 * a for a in range(attempts)]
    steps = [t for t, _ in json.loads((tmp_path / "run" / "progress.json").read_text())["stages"][0]["ecr_history"]]
    assert steps == sorted(set(steps))


def test_one_attempt_by_default(composer, tmp_path: Path, monkeypatch, first_policy: Path) -> None:
    scripted_spec(monkeypatch, [])
    summary = train(spec_cfg(composer, tmp_path, first_policy), tmp_path / "run")
    assert summary["stages"][0]["attempts"] == 1 and summary["total_timesteps"] == 4096


def test_resume_after_a_kill_between_attempts_starts_the_new_attempt_afresh(
    composer,
    tmp_path: Path,
    monkeypatch,
    first_policy: Path,
) -> None:
    """Killed right after attempt 2 was decided: the resume must not continue attempt 1's
    checkpoint, nor repeat attempt 1."""
    scripted_spec(monkeypatch, [])
    cfg = spec_cfg(composer, tmp_path, first_policy, "+budget.stop.attempts=2", "budget.checkpoint_every=2048")
    original = stage_module.StageRun._attempt

    def killed_at_attempt_two(self):  # type: ignore[no-untyped-def]
        if self.record.attempt == 2:
            raise RuntimeError("killed")
        return original(self)

    monkeypatch.setattr(stage_module.StageRun, "_attempt", killed_at_attempt_two)
    with pytest.raises(RuntimeError, match="killed"):
        train(cfg, tmp_path / "run")
    assert not (tmp_path / "run" / "1_omega3" / "checkpoint.zip").exists()
    monkeypatch.setattr(stage_module.StageRun, "_attempt", original)
    loads = recorded_loads(monkeypatch)
    with open_dict(cfg):
        cfg.resume = str(tmp_path / "run")
    summary = train(cfg, tmp_path / "unused")
    assert [(path, seed, start) for path, seed, start in loads] == [(first_policy, 100, 4096)]
    assert summary["stages"][0]["attempts"] == 2 and summary["total_timesteps"] == 8192


def test_every_stage_runs_with_its_own_torch_threads(composer, tmp_path: Path, monkeypatch) -> None:
    calls: list[int] = []
    monkeypatch.setattr(stage_module.torch, "set_num_threads", calls.append)
    cfg = omega1_omega3_cfg(composer, tmp_path, "evaluation.enabled=false", "+curriculum.stages.omega3.ppo.torch_threads=2")
    train(cfg, tmp_path / "run")
    assert calls == [1, 2]


def test_a_run_that_fails_midway_is_failed_in_mlflow_not_left_running(composer, tmp_path: Path, monkeypatch) -> None:
    def broken(self) -> None:  # e.g. a node running out of disk in the middle of a stage
        raise OSError("No space left on device")

    monkeypatch.setattr(stage_module.StageRun, "run", broken)
    with pytest.raises(OSError, match="No space"):
        train(smoke_cfg(composer, tmp_path), tmp_path / "run")
    runs = mlflow_runs(tmp_path)
    assert len(runs) == 2  # the parent and the stage that failed
    assert {r.info.status for r in runs} == {"FAILED"}
    parent = next(r for r in runs if "mlflow.parentRunId" not in r.data.tags)
    assert parent.data.tags["error"] == "OSError: No space left on device"
