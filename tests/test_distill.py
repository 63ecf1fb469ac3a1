"""Distillation: a stage that imitates the reference controller (DAgger) instead of PPO, and
the inverses it needs (a teacher's RPMs as the student's actions)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from quadcurr.controllers.loading import load_policy, policy_from_state_dict
from quadcurr.controllers.reference import ReferenceController, ReferenceWeights
from quadcurr.envs.vec_env import QuadVecEnv
from quadcurr.errors import ConfigError
from quadcurr.evaluation.rollout import fly
from quadcurr.runfiles import CHECKPOINT, POLICY_FILE
from quadcurr.sim import SimSettings, make_simulator
from quadcurr.task.actions import ActionSettings, actions_to_rpm, rpm_to_actions
from quadcurr.task.observers import MotorCorrection, ObserverSettings
from quadcurr.training import distill as distill_module
from quadcurr.training.curriculum import load_plan
from quadcurr.training.distill import TeacherAndStudent, fit_actor
from quadcurr.training.ppo import new_ppo
from quadcurr.training.runner import train
from quadcurr.training.settings import DistillSettings
from quadcurr.vehicle import load_vehicle

DISTILL_ONLY = [
    "experiment=crazyflie",
    "curriculum=crazyflie_distill",
    "curriculum.warmup=false",
    "+curriculum.stages.omega1.enabled=false",
    "+curriculum.stages.omega2.enabled=false",
    "+curriculum.stages.omega3.enabled=false",
    "curriculum.stages.distill.distill.iterations=2",
    "curriculum.stages.distill.distill.flights=12",
    "curriculum.stages.distill.distill.seconds=2.0",
    "curriculum.stages.distill.distill.epochs=3",
    "budget.stop.spec.trials=16",
    "evaluation.enabled=false",
    "progress=false",
]


def distill_cfg(composer, tmp_path: Path, *overrides: str):  # type: ignore[no-untyped-def]
    return composer("train", [*DISTILL_ONLY, f"mlflow.tracking_uri=sqlite:///{tmp_path}/mlflow.db", *overrides])


def gentle_starts(n: int, seed: int = 0) -> np.ndarray:
    """Starts near the target (0, 0, 1), slow: what the teacher flies inside the action band."""
    rng = np.random.default_rng(seed)
    starts = np.zeros((n, 12))
    starts[:, :3] = np.array([0.0, 0.0, 1.0]) + rng.uniform(-0.05, 0.05, (n, 3))
    starts[:, 5] = rng.uniform(-0.1, 0.1, n)
    return starts


def test_rpm_to_actions_inverts_the_action_map() -> None:
    settings = ActionSettings(scale=0.2)
    actions = np.random.default_rng(0).uniform(-1, 1, (50, 4))
    rpm = actions_to_rpm(actions, 20000.0, 30000.0, settings)
    np.testing.assert_allclose(rpm_to_actions(rpm, 20000.0, settings), actions, atol=1e-12)
    # beyond the band: the nearest action, at its end
    np.testing.assert_array_equal(
        rpm_to_actions(np.array([[0.0, 10000.0, 25000.0, 29000.0]]), 20000.0, settings), [[-1, -1, 1, 1]]
    )


def test_the_corrections_request_is_what_gives_the_rpm_asked_for() -> None:
    vehicle = load_vehicle("cf21")
    correction = MotorCorrection(vehicle, ObserverSettings(motor_tau=0.15), 1 / 30)
    rng = np.random.default_rng(1)
    states = np.zeros((8, 12))
    states[:, 2] = 1.0
    for _ in range(5):  # estimates away from zero: the drone falls and turns other than commanded
        states[:, 6:] += rng.normal(0, 0.2, (8, 6))
        correction.observe(states)
        correction(states, np.full((8, 4), vehicle.hover_rpm))
    correction.observe(states)
    assert np.all(np.abs(correction._lift.current) > 0) and np.all(np.abs(correction._torque.current) > 0)
    asked = vehicle.hover_rpm * rng.uniform(0.9, 1.1, (8, 4))
    np.testing.assert_allclose(correction(states, correction.requested(asked)), asked, rtol=1e-9)


def test_advising_then_following_is_a_call() -> None:
    vehicle, sim = load_vehicle("cf21"), SimSettings(backend="vector")
    called, split = (ReferenceController(vehicle, ReferenceWeights(), sim) for _ in range(2))
    starts, target = gentle_starts(4), np.array([[0.0, 0.0, 1.0, 0.0]] * 4)
    for controller in (called, split):
        controller.know(None)
        controller.reset(4)
    states = starts
    for _ in range(10):
        rpm = split.advise(states, target)
        split.follow(rpm)
        np.testing.assert_array_equal(called(states, target), rpm)
        states = states + 0.01  # any sequence of states will do: both see the same
    np.testing.assert_array_equal(called._motor, split._motor)


def test_with_the_whole_share_the_student_flies_exactly_what_the_teacher_does() -> None:
    """The teacher's RPMs pass through the student's actions, action map and motor correction
    and come out as they went in: the labels are the actions that give the teacher's commands."""
    vehicle, sim = load_vehicle("cf21"), SimSettings(backend="vector")
    starts, targets = gentle_starts(6), np.tile([0.0, 0.0, 1.0, 0.0], (6, 1))
    alone = fly(make_simulator(vehicle, sim, 6), ReferenceController(vehicle, ReferenceWeights(), sim), starts, targets, 60)
    flyer = TeacherAndStudent(load_policy(), ReferenceController(vehicle, ReferenceWeights(), sim), 1.0, seed=0)
    taught = fly(make_simulator(vehicle, sim, 6), flyer, starts, targets, 60)
    labels = np.concatenate(flyer.labels)
    assert np.abs(labels).max() < 1, "the test must stay inside the action band"
    np.testing.assert_allclose(taught.states, alone.states, atol=1e-6)
    assert len(labels) == len(np.concatenate(flyer.observations)) == 6 * 60


def test_fitting_the_actor_brings_it_to_the_teacher(composer, tmp_path: Path) -> None:
    plan = load_plan(distill_cfg(composer, tmp_path))
    stage = plan.stages[0]
    env = QuadVecEnv(stage.ppo.n_envs, plan.vehicle, plan.sim, stage.task, stage.domain, 0, stage.dynamics)
    model = new_ppo(env, stage.ppo, 0)
    student = policy_from_state_dict(model.policy.state_dict(), plan.policy_header(stage))
    flyer = TeacherAndStudent(student, ReferenceController(plan.vehicle, ReferenceWeights(), plan.sim), 1.0, seed=0)
    starts = stage.domain.sample(np.random.default_rng(0), 8)  # far starts: the teacher acts far from hover
    fly(make_simulator(plan.vehicle, plan.sim, 8), flyer, starts, np.tile([0.0, 0.0, 1.0, 0.0], (8, 1)), 60)
    obs, labels = np.concatenate(flyer.observations), np.concatenate(flyer.labels)

    def error() -> float:
        return float(np.mean((student_actions(model, obs) - labels) ** 2))

    before = error()
    fit_actor(model.policy, obs, labels, DistillSettings(epochs=40, batch_size=256), seed=0)
    after = error()
    assert after < 0.3 * before
    env.close()


def student_actions(model, obs: np.ndarray) -> np.ndarray:  # type: ignore[no-untyped-def]
    import torch

    with torch.no_grad():
        return model.policy.get_distribution(torch.as_tensor(obs)).distribution.mean.numpy()


@pytest.mark.parametrize(
    ("override", "key"),
    [
        ("curriculum.stages.distill.distill.teacher_share=[1.5]", "curriculum.stages.distill.distill.teacher_share"),
        ("curriculum.stages.distill.distill.teacher_share=[]", "curriculum.stages.distill.distill.teacher_share"),
        ("curriculum.stages.distill.distill.iterations=0", "curriculum.stages.distill.distill.iterations"),
        ("curriculum.stages.distill.distill.seconds=0", "curriculum.stages.distill.distill.seconds"),
        ("+curriculum.stages.distill.distill.rounds=3", "curriculum.stages.distill.distill.rounds"),
        ("+curriculum.stages.distill.autocurriculum.step=0.1", "curriculum.stages.distill.distill"),
    ],
)
def test_bad_distillation_settings_fail_naming_the_key(composer, tmp_path: Path, override: str, key: str) -> None:
    with pytest.raises(ConfigError, match=key.replace(".", r"\.")):
        load_plan(distill_cfg(composer, tmp_path, override))


def test_a_distillation_stage_hands_on_a_policy_and_counts_its_samples(composer, tmp_path: Path) -> None:
    summary = train(distill_cfg(composer, tmp_path), tmp_path / "run")
    (stage,) = summary["stages"]
    assert stage["name"] == "distill" and stage["stop_reason"] == "iterations"
    assert stage["timesteps"] == 2 * 12 * 60  # iterations × flights × steps
    stage_dir = tmp_path / "run" / "1_distill"
    assert sorted(p.name for p in stage_dir.iterdir()) == ["final.zip", POLICY_FILE]  # no checkpoint or data left
    policy = load_policy(stage_dir / POLICY_FILE)
    assert policy.header.observation.action_history == 8 and policy.header.observation.rate_history == 8
    assert policy(gentle_starts(3), np.tile([0.0, 0.0, 1.0, 0.0], (3, 1))).shape == (3, 4)


def test_a_distillation_killed_after_an_iteration_resumes_at_the_next_and_ends_as_if_never_killed(
    composer, tmp_path: Path, monkeypatch
) -> None:
    whole = train(distill_cfg(composer, tmp_path), tmp_path / "whole")
    real_fly, calls = distill_module.DistillRun._fly, []

    def killed_in_the_second(self, *args):  # type: ignore[no-untyped-def]
        calls.append(args)
        if len(calls) == 2:
            raise RuntimeError("killed")
        return real_fly(self, *args)

    monkeypatch.setattr(distill_module.DistillRun, "_fly", killed_in_the_second)
    with pytest.raises(RuntimeError, match="killed"):
        train(distill_cfg(composer, tmp_path), tmp_path / "killed")
    assert distill_module.Recorded.read(tmp_path / "killed" / "1_distill" / CHECKPOINT).iterations == 1
    monkeypatch.setattr(distill_module.DistillRun, "_fly", real_fly)
    resumed = train(distill_cfg(composer, tmp_path, f"resume={tmp_path / 'killed'}"), tmp_path / "unused")
    assert resumed["stages"][0]["timesteps"] == whole["stages"][0]["timesteps"]
    with (
        np.load(tmp_path / "whole" / "1_distill" / POLICY_FILE) as a,
        np.load(tmp_path / "killed" / "1_distill" / POLICY_FILE) as b,
    ):
        for name in a.files:
            if name != "header":
                np.testing.assert_array_equal(a[name], b[name], err_msg=name)
    progress = json.loads((tmp_path / "killed" / "progress.json").read_text())
    assert progress["stages"][0]["stop_reason"] == "iterations"
