"""curriculum=auto: the start domain grows with measured success, shrinks on a collapse, the
schedule is logged and survives a kill and resume."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest
from omegaconf import open_dict

from quadcurr.errors import ConfigError
from quadcurr.task.domains import DomainMixture, InitDomain, PositionRegion
from quadcurr.training import stage as stage_module
from quadcurr.training.autocurriculum import AutoCurriculum, task_at, training_starts
from quadcurr.training.curriculum import load_plan
from quadcurr.training.runner import train

EVERY = 2048  # one smoke rollout: a check after every rollout


def auto_cfg(composer, tmp_path: Path, *overrides: str):
    return composer(
        "train",
        [
            "curriculum=auto",
            "experiment=smoke",
            "budget.stop.max_timesteps=20480",  # ten rollouts
            "budget.checkpoint_every=1_000_000",  # checkpoints only where the difficulty moves
            f"curriculum.stages.auto.autocurriculum.every={EVERY}",
            "evaluation.enabled=false",
            "progress=false",
            f"mlflow.tracking_uri=sqlite:///{tmp_path}/mlflow.db",
            *overrides,
        ],
    )


def scripted_checks(monkeypatch, success_at: dict[int, float], seen: list) -> None:
    """Each difficulty check scores ``success_at[check number]`` (0.95 if absent), keyed by the
    stage's timesteps so a resumed run sees the same scores at the same checks."""

    def check(self) -> dict[str, float]:
        number = self.record.timesteps // EVERY
        seen.append((number, self.record.difficulty, self.env.task.domain, self.env.task.settings.out_of_bounds))
        return self._move_difficulty(success_at.get(number, 0.95))

    monkeypatch.setattr(stage_module.StageRun, "_difficulty_check", check)


SCRIPT = {3: 0.3, 4: 0.7}  # a collapse at the third check, a middling score at the fourth


def test_the_difficulty_rises_on_success_falls_on_a_collapse_and_moves_the_start_domain(
    composer, tmp_path: Path, monkeypatch
) -> None:
    seen: list = []
    scripted_checks(monkeypatch, SCRIPT, seen)
    summary = train(auto_cfg(composer, tmp_path), tmp_path / "run")
    history = [(t, d, s) for t, d, s in summary["stages"][0]["difficulty_history"]]
    assert history == [
        (0, 0.0, None),
        (2048, 0.1, 0.95),
        (4096, 0.2, 0.95),
        (6144, 0.1, 0.3),  # collapse: back one step
        # check 4 scored 0.7: between lower_at and raise_at, no change
        (10240, 0.2, 0.95),
        (12288, 0.3, 0.95),
        (14336, 0.4, 0.95),
        (16384, 0.5, 0.95),
        (18432, 0.6, 0.95),
        (20480, 0.7, 0.95),
    ]
    target = load_plan(auto_cfg(composer, tmp_path)).stages[0].domain
    for _, difficulty, domain, _ in seen:  # episodes start from the target domain scaled by the difficulty
        assert domain == target.scaled(difficulty)
    assert seen[0][2].position.shape == "point" and seen[0][2].linear_velocity == (0.0, 0.0)

    from mlflow.tracking import MlflowClient

    client = MlflowClient(f"sqlite:///{tmp_path}/mlflow.db")
    stage_run = next(
        r for r in client.search_runs([client.get_experiment_by_name("quadcurr").experiment_id]) if "stage" in r.data.tags
    )
    logged = [(m.step, m.value) for m in client.get_metric_history(stage_run.info.run_id, "difficulty")]
    assert [d for _, d in logged] == [0.1, 0.2, 0.1, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7]  # every check, with the success
    assert (tmp_path / "run" / "ecr.png").stat().st_size > 0


def test_a_kill_midway_through_the_schedule_resumes_onto_the_same_schedule(composer, tmp_path: Path, monkeypatch) -> None:
    seen: list = []
    scripted_checks(monkeypatch, SCRIPT, seen)
    uninterrupted = train(auto_cfg(composer, tmp_path / "a"), tmp_path / "a" / "run")["stages"][0]["difficulty_history"]

    original = stage_module.StageRun.after_rollout

    def killed_before_check_eight(self, metrics):  # a SIGKILL: no checkpoint, no clean-up of the stage
        if self.model.num_timesteps >= 8 * EVERY:
            raise RuntimeError("killed")
        return original(self, metrics)

    monkeypatch.setattr(stage_module.StageRun, "after_rollout", killed_before_check_eight)
    run_dir = tmp_path / "b" / "run"
    with pytest.raises(RuntimeError, match="killed"):
        train(auto_cfg(composer, tmp_path / "b"), run_dir)
    progress = json.loads((run_dir / "progress.json").read_text())["stages"][0]
    assert progress["difficulty"] == 0.4 and progress["stop_reason"] is None  # saved at its last move (check 7)
    assert progress["timesteps"] == 7 * EVERY
    monkeypatch.setattr(stage_module.StageRun, "after_rollout", original)
    cfg = auto_cfg(composer, tmp_path / "b")
    with open_dict(cfg):
        cfg.resume = str(run_dir)
    seen.clear()
    resumed = train(cfg, tmp_path / "unused")["stages"][0]["difficulty_history"]
    assert resumed == uninterrupted
    target = load_plan(cfg).stages[0].domain
    assert seen[0][:2] == (8, 0.4) and seen[0][2] == target.scaled(0.4)  # the resumed episodes start where it stood
    assert seen[0][3] == "truncate"  # and end as the growing rule says below d = 1


@pytest.mark.parametrize(
    "override, key",
    [
        ("curriculum.stages.auto.autocurriculum.step=0", "curriculum.stages.auto.autocurriculum.step"),
        ("curriculum.stages.auto.autocurriculum.lower_at=0.95", "curriculum.stages.auto.autocurriculum.lower_at"),
        ("curriculum.stages.auto.autocurriculum.start=1.5", "curriculum.stages.auto.autocurriculum.start"),
        ("+curriculum.stages.auto.autocurriculum.speed=2", "curriculum.stages.auto.autocurriculum.speed"),
        ("+curriculum.stages.auto.stop.attempts=2", "curriculum.stages.auto.stop.attempts"),
        ("curriculum.stages.auto.autocurriculum.phases=[[wind]]", "curriculum.stages.auto.autocurriculum.phases"),
        ("curriculum.stages.auto.autocurriculum.phases=[[]]", "curriculum.stages.auto.autocurriculum.phases"),
        ("curriculum.stages.auto.autocurriculum.phases=[[yaw],[yaw]]", "curriculum.stages.auto.autocurriculum.phases"),
        ("curriculum.stages.auto.autocurriculum.target_share=1", "curriculum.stages.auto.autocurriculum.target_share"),
        (
            "curriculum.stages.auto.autocurriculum.growing_out_of_bounds=wrap",
            "curriculum.stages.auto.autocurriculum.growing_out_of_bounds",
        ),
    ],
)
def test_bad_autocurriculum_settings_fail_by_name(composer, tmp_path: Path, override: str, key: str) -> None:
    with pytest.raises(ConfigError) as info:
        load_plan(auto_cfg(composer, tmp_path, override))
    assert info.value.key == key


def test_phases_grow_one_group_of_the_domain_after_the_other(composer, tmp_path: Path) -> None:
    from quadcurr.training.autocurriculum import start_distribution

    stage = load_plan(
        auto_cfg(composer, tmp_path, "curriculum.stages.auto.autocurriculum.phases=[[position,yaw],[attitude,velocity]]")
    ).stages[0]
    assert stage.auto is not None
    quarter, _ = start_distribution(stage.auto, stage.domain, stage.dynamics, 0.25)
    assert quarter == stage.domain.scaled(0.5, ("position", "yaw")).scaled(0.0, ("attitude", "velocity"))
    three_quarters, _ = start_distribution(stage.auto, stage.domain, stage.dynamics, 0.75)
    assert three_quarters.position == stage.domain.position and three_quarters.yaw_deg == (-180.0, 180.0)
    assert three_quarters.roll_deg == (-7.5, 7.5) and three_quarters.linear_velocity == (-0.5, 0.5)
    assert start_distribution(stage.auto, stage.domain, stage.dynamics, 1.0)[0] == stage.domain


def test_with_no_phases_only_the_mismatch_spread_grows(composer, tmp_path: Path) -> None:
    from quadcurr.training.autocurriculum import start_distribution

    overrides = ("curriculum.stages.auto.autocurriculum.phases=[]", "dynamics.mass_scale=[0.8,1.2]")
    stage = load_plan(auto_cfg(composer, tmp_path, *overrides)).stages[0]
    assert stage.auto is not None
    domain, dynamics = start_distribution(stage.auto, stage.domain, stage.dynamics, 0.25)
    assert domain == stage.domain
    assert dynamics.spread == pytest.approx(0.25 * stage.dynamics.spread)
    assert dynamics.effective("mass_scale") == pytest.approx((0.95, 1.05))


def test_the_rule_moves_by_one_step_within_zero_and_one() -> None:
    rule = AutoCurriculum(step=0.25, raise_at=0.9, lower_at=0.5)
    assert rule.next_difficulty(0.5, 0.9) == 0.75
    assert rule.next_difficulty(0.75, 0.99) == 1.0
    assert rule.next_difficulty(1.0, 1.0) == 1.0
    assert rule.next_difficulty(0.5, 0.6) == 0.5
    assert rule.next_difficulty(0.25, 0.49) == 0.0
    assert rule.next_difficulty(0.0, 0.0) == 0.0


def test_a_scaled_domain_shrinks_every_range_towards_rest_at_its_centre() -> None:
    omega3 = InitDomain(
        PositionRegion("cylinder", (0.0, 0.0, 1.0), radius=2.0, height=2.0),
        (-15.0, 15.0),
        (-15.0, 15.0),
        (-180.0, 180.0),
        (-1.0, 1.0),
        (-1.0, 1.0),
    )
    assert omega3.scaled(1.0) == omega3
    half = omega3.scaled(0.5)
    assert (half.position.radius, half.position.height, half.roll_deg, half.yaw_deg, half.angular_velocity) == (
        1.0,
        1.0,
        (-7.5, 7.5),
        (-90.0, 90.0),
        (-0.5, 0.5),
    )
    starts = half.sample(np.random.default_rng(0), 4000)
    assert half.position.contains(starts[:, :3]).all()
    assert np.abs(starts[:, 3:5]).max() <= np.radians(7.5) and np.abs(starts[:, 6:]).max() <= 0.5
    assert np.abs(starts[:, 3:5]).max() > np.radians(7.0)  # the ranges are filled, not collapsed
    moving = omega3.scaled(0.5, ("attitude", "velocity"))  # position and yaw start at full range
    assert (moving.position, moving.yaw_deg, moving.roll_deg, moving.linear_velocity) == (
        omega3.position,
        (-180.0, 180.0),
        (-7.5, 7.5),
        (-0.5, 0.5),
    )
    rest = omega3.scaled(0.0).sample(np.random.default_rng(0), 10)
    assert np.array_equal(rest, np.tile([0, 0, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0], (10, 1)))


def test_a_target_share_mixes_far_starts_into_training_but_not_into_the_checks(composer, tmp_path: Path, monkeypatch) -> None:
    trained_from: list = []
    checked_on: list = []
    original = stage_module.StageRun._difficulty_check

    logged: list = []

    def check(self) -> dict[str, float]:
        trained_from.append((self.record.difficulty, self.env.task.domain))
        logged.append(original(self))
        return logged[-1]

    def scored(plan, stage, policy, at=None) -> dict[str, float]:
        checked_on.append(at[0])
        return {"eval/success_rate": 0.95, "eval/pos_error_m_median": 0.01, "eval/yaw_error_deg_median": 0.5}

    monkeypatch.setattr(stage_module.StageRun, "_difficulty_check", check)
    monkeypatch.setattr(stage_module, "spec_success_rate", scored)
    cfg = auto_cfg(
        composer, tmp_path, "curriculum.stages.auto.autocurriculum.target_share=0.25", "budget.stop.max_timesteps=6144"
    )
    train(cfg, tmp_path / "run")
    target = load_plan(cfg).stages[0].domain
    assert [d for d, _ in trained_from] == [0.0, 0.1, 0.2]
    assert logged[0]["difficulty/check_pos_error_m_median"] == 0.01  # what a check missed by is logged beside it
    assert logged[0]["difficulty/check_yaw_error_deg_median"] == 0.5
    for (difficulty, domain), flown in zip(trained_from, checked_on, strict=True):
        assert domain == DomainMixture(target.scaled(difficulty), target, 0.25)
        assert flown == target.scaled(difficulty)

    states = DomainMixture(target.scaled(0.0), target, 0.25).sample(np.random.default_rng(0), 8000)
    at_rest = np.all(states == target.scaled(0.0).sample(np.random.default_rng(0), 1), axis=1)
    assert abs((~at_rest).mean() - 0.25) < 0.02
    assert target.position.contains(states[~at_rest, :3]).all()
    assert training_starts(AutoCurriculum(target_share=0.25), target, target) == target  # at d = 1 the target alone
    assert training_starts(AutoCurriculum(), target, target.scaled(0.5)) == target.scaled(0.5)


def test_a_vertex_share_weights_the_training_draws_but_not_the_checks(composer, tmp_path: Path, monkeypatch) -> None:
    trained_on: list = []
    checked_on: list = []
    original = stage_module.StageRun._difficulty_check

    def check(self) -> dict[str, float]:
        trained_on.append(self.env.task.dynamics)
        return original(self)

    def scored(plan, stage, policy, at=None) -> dict[str, float]:
        checked_on.append(at[1])
        return {"eval/success_rate": 0.95, "eval/pos_error_m_median": 0.01, "eval/yaw_error_deg_median": 0.5}

    monkeypatch.setattr(stage_module.StageRun, "_difficulty_check", check)
    monkeypatch.setattr(stage_module, "spec_success_rate", scored)
    cfg = auto_cfg(composer, tmp_path, "dynamics=realistic", "dynamics.vertex_share=0.5", "budget.stop.max_timesteps=6144")
    train(cfg, tmp_path / "run")
    assert len(trained_on) == len(checked_on) == 3
    assert trained_on[0] is None, "at difficulty 0 the spread is the model's"
    for trained, checked in zip(trained_on[1:], checked_on[1:], strict=True):
        assert trained.vertex_share == 0.5 and checked.vertex_share == 0.0
        assert dataclasses.replace(checked, vertex_share=0.5) == trained, "the same ranges and spread"


def test_growing_out_of_bounds_ends_episodes_its_way_below_full_difficulty_and_the_targets_way_at_it(
    composer, tmp_path: Path, monkeypatch
) -> None:
    seen: list = []  # (difficulty, how the training env ends an episode that leaves the region)

    def difficulty_check(self) -> dict[str, float]:
        seen.append((self.record.difficulty, self.env.task.settings.out_of_bounds))
        return self._move_difficulty(0.95)

    def collapsed_spec_check(self) -> dict[str, float]:
        seen.append((self.record.difficulty, self.env.task.settings.out_of_bounds))
        return {"eval/success_rate": 0.3, "eval/pos_error_m_median": 1.0}

    monkeypatch.setattr(stage_module.StageRun, "_difficulty_check", difficulty_check)
    monkeypatch.setattr(stage_module.StageRun, "_spec_check", collapsed_spec_check)
    cfg = auto_cfg(
        composer,
        tmp_path,
        "curriculum.stages.auto.task.out_of_bounds=terminate",
        "curriculum.stages.auto.autocurriculum.growing_out_of_bounds=truncate",
        "curriculum.stages.auto.autocurriculum.step=0.5",
        "budget.stop.spec={every: 2048, trials: 8, seconds: 2.0, success_rate: 0.98, keep_best: false}",
        "budget.stop.max_timesteps=10240",
    )
    train(cfg, tmp_path / "run")
    # up to 1 over two checks, a collapse at 1 back to 0.5, up again, down again
    assert [d for d, _ in seen[:5]] == [0.0, 0.5, 1.0, 0.5, 1.0]
    assert seen[0] == (0.0, "truncate")  # the env is built with the growing rule
    assert all(mode == ("terminate" if d == 1 else "truncate") for d, mode in seen)
    task = load_plan(cfg).stages[0].task
    assert task_at(AutoCurriculum(), task, 0.5) is task  # without the rule: the target's task at every d
