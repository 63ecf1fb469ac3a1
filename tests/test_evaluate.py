"""``quadcurr evaluate``: the files it writes agree with each other, scenarios are what they
say, bad input is one clear line."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from quadcurr.evaluation.metrics import trial_metrics
from quadcurr.evaluation.scenarios import DisturbanceScenario, InspectionScenario, RobustScenario, Waypoint
from quadcurr.evaluation.scoring import INITIAL_COLUMNS, summarize
from quadcurr.task.domains import PositionRegion


def evaluate(tmp_path: Path, *overrides: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [
            sys.executable,
            "-m",
            "quadcurr.cli",
            "evaluate",
            "progress=false",
            f"hydra.run.dir={tmp_path}/out",
            f"mlflow.tracking_uri=sqlite:///{tmp_path}/mlflow.db",
            *overrides,
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )


# conf/controller/pid.yaml's gains are cf2x's (instant motors): on cf21 they settle too slowly
PID_VEHICLE = "vehicle=cf2x"


def test_pid_observers_evaluation_writes_consistent_files(tmp_path: Path) -> None:
    result = evaluate(tmp_path, "controller=pid", PID_VEHICLE, "scenario=robust", "scenario.trials=30")
    assert result.returncode == 0, result.stderr
    out = tmp_path / "out"
    metrics = json.loads((out / "metrics.json").read_text())
    rows = pd.read_csv(out / "trials.csv")
    data = np.load(out / "trajectories.npz")
    assert {"scenario", "controller", "backend", "policy", "overall", "regions"} <= set(metrics)
    assert metrics["backend"] == "pybullet" and metrics["controller"] == "pid"
    assert list(metrics["regions"]) == ["A", "B", "C"] and len(rows) == 30
    assert data["states"].shape == (30, 241, 12) and data["rpms"].shape == (30, 241, 4) and data["t"].shape == (241,)
    # the metrics are recomputable from the saved data
    recomputed = trial_metrics(data["t"], data["states"], data["targets"])
    np.testing.assert_allclose(rows["pos_error_m"], recomputed["pos_error_m"])
    np.testing.assert_array_equal(rows["success"], recomputed["success"])
    np.testing.assert_allclose(rows[INITIAL_COLUMNS], data["states"][:, 0])
    for region in ("A", "B", "C"):
        expected = summarize(rows[rows["group"] == region])
        assert metrics["regions"][region] == pytest.approx(expected)
    assert metrics["overall"]["trials"] == 30
    # a real controller: the spec in most region-A trials
    assert metrics["regions"]["A"]["success_rate"] >= 0.8
    for plot in ("trajectories_3d.png", "states.png", "rpms.png"):
        assert (out / plot).stat().st_size > 10_000
    from mlflow.tracking import MlflowClient

    client = MlflowClient(f"sqlite:///{tmp_path}/mlflow.db")
    (run,) = client.search_runs([client.get_experiment_by_name("quadcurr").experiment_id])
    assert run.data.tags["scenario"] == "robust"
    assert run.data.metrics["A/success_rate"] == metrics["regions"]["A"]["success_rate"]


def test_inspection_with_pid_reports_every_waypoint(tmp_path: Path) -> None:
    result = evaluate(tmp_path, "controller=pid", PID_VEHICLE, "scenario=inspection", "sim.backend=vector")
    assert result.returncode == 0, result.stderr
    metrics = json.loads((tmp_path / "out" / "metrics.json").read_text())
    waypoints = metrics["waypoints"]
    assert len(waypoints) == 10 and "wall4" in waypoints
    assert all(w["trials"] == 1 for w in waypoints.values())
    assert metrics["overall"]["success_rate"] >= 0.9
    assert (tmp_path / "out" / "inspection_3d.png").exists()


@pytest.mark.parametrize(
    ("overrides", "message"),
    [
        (["scenario=nope"], "scenario"),
        (["policy=/no/such/run"], "no policy at"),
        (["controller=pid", "scenario.trials=0"], "trials"),
        (["controller=pid", "sim.backend=gpu"], "backend"),
        (["controller=pid", "controller.tilt_p=fast"], "controller.tilt_p"),
        (["controller=pid_observers", "controller.torque_disturbance_tau=-0.1"], "controller.torque_disturbance_tau"),
        (["controller=pid_observers", "controller.torque_model_tau=-0.1"], "controller.torque_model_tau"),
        (["observers={motor_tau: -0.1}"], "observers.motor_tau"),
        (["observers={lift_tau: 0}"], "observers.lift_tau"),
        (["controller=pid", "observers={}"], "observers"),
        (["controller=ppo_observed", "observers={}"], "observers"),
        (["controller=pid", "policy=x"], "policy"),
        (["controller=pid", "+foo=1"], "invalid config 'foo': unknown key"),
    ],
)
def test_bad_input_is_one_line_before_anything_flies(tmp_path: Path, overrides: list[str], message: str) -> None:
    result = evaluate(tmp_path, *overrides)
    assert result.returncode != 0
    assert message in result.stderr and "Traceback" not in result.stderr
    assert not (tmp_path / "out" / "metrics.json").exists()


def test_robust_trials_split_evenly_inside_their_regions() -> None:
    regions = {
        "A": PositionRegion("cylinder", (0.0, 0.0, 1.0), 1.5, 0.0, 1.5),
        "B": PositionRegion("annulus", (0.0, 0.0, 1.0), 2.0, 1.5, 2.0),
    }
    scenario = RobustScenario(regions=regions, trials=7)
    plan = scenario.plan(seed=4, dt=1 / 30, mass=0.027)
    groups = [s.group for s in plan.segments]
    assert groups == ["A"] * 4 + ["B"] * 3
    for name, region in regions.items():
        idx = [s.trial for s in plan.segments if s.group == name]
        assert region.contains(plan.starts[idx, :3]).all()
    np.testing.assert_array_equal(plan.starts, scenario.plan(seed=4, dt=1 / 30, mass=0.027).starts)
    assert not np.array_equal(plan.starts, scenario.plan(seed=5, dt=1 / 30, mass=0.027).starts)


def test_inspection_segments_hold_their_own_waypoint() -> None:
    scenario = InspectionScenario(waypoints=(Waypoint((1.0, 0.0, 1.0), 170.0, 2.0), Waypoint((0.0, 1.0, 2.0), -170.0, 3.0)))
    plan = scenario.plan(seed=0, dt=0.5, mass=0.027)
    first, second = plan.segments
    assert (first.first, first.last, second.first, second.last) == (0, 3, 4, 10)
    np.testing.assert_allclose(plan.targets[0, 0:4], [[1.0, 0.0, 1.0, np.radians(170.0)]] * 4)
    np.testing.assert_allclose(plan.targets[0, 4:11], [[0.0, 1.0, 2.0, np.radians(-170.0)]] * 7)


def test_disturbance_kick_is_the_impulse_over_the_mass() -> None:
    scenario = DisturbanceScenario(impulses_Ns=(0.01,), direction=(0.0, 3.0, 4.0), trials=2)
    plan = scenario.plan(seed=0, dt=1 / 30, mass=0.027)
    (step,) = plan.kicks
    assert step == 30
    np.testing.assert_allclose(plan.kicks[step], [[0.0, 0.6 * 0.01 / 0.027, 0.8 * 0.01 / 0.027]] * 2)
    assert all(s.first == 30 for s in plan.segments)


def test_pid_recovers_from_pushes(vehicle) -> None:
    from quadcurr.controllers.pid import PIDController, PIDGains
    from quadcurr.evaluation.flights import fly_plan
    from quadcurr.evaluation.scoring import score_segments
    from quadcurr.sim import SimSettings

    settings = SimSettings(backend="vector")
    plan = DisturbanceScenario(impulses_Ns=(0.01,), trials=6).plan(seed=1, dt=settings.dt, mass=vehicle.mass)
    flights = fly_plan(plan, PIDController(vehicle, PIDGains(), settings.dt), vehicle, settings)
    push = next(iter(plan.kicks))
    speed_after = np.linalg.norm(flights.states[:, push, 6:9], axis=1)
    np.testing.assert_allclose(speed_after, 0.01 / vehicle.mass, rtol=0.02)
    rows = score_segments(flights, plan.segments)
    assert rows["success"].all() and (rows["settling_time_s"] > 0).all()


@pytest.mark.parametrize(("chosen", "name", "vehicle"), [(None, "crazyflie", "cf21"), ("paper", "paper", "cf2x")])
def test_each_shipped_policy_reproduces_its_own_metrics(tmp_path: Path, chosen: str | None, name: str, vehicle: str) -> None:
    """No policy=: the real-Crazyflie one, on its cf21; policy=paper: the paper's, on cf2x."""
    from quadcurr.controllers.loading import SHIPPED_BY_NAME

    shipped = json.loads((SHIPPED_BY_NAME[name].parent / "metrics.json").read_text())
    result = evaluate(tmp_path, "scenario.trials=30", "seed=0", *([f"policy={chosen}"] if chosen else []))
    assert result.returncode == 0, result.stderr
    fresh = json.loads((tmp_path / "out" / "metrics.json").read_text())
    assert fresh["policy"] == (chosen or "shipped") and fresh["backend"] == "pybullet"
    assert fresh["vehicle"] == vehicle
    assert fresh["overall"] == pytest.approx(shipped["overall"])
    for region, summary in shipped["regions"].items():
        assert fresh["regions"][region] == pytest.approx(summary)
    assert fresh["overall"]["success_rate"] >= 29 / 30


def test_shipped_policy_flies_the_inspection_mission_at_any_yaw(tmp_path: Path) -> None:
    result = evaluate(tmp_path, "scenario=inspection", "sim.backend=vector")
    assert result.returncode == 0, result.stderr
    rows = pd.read_csv(tmp_path / "out" / "trials.csv")
    assert len(rows) == 10 and rows["success"].all(), rows[["group", "settling_time_s", "pos_error_m", "yaw_error_deg"]]
    # the mission asks for yaws far outside the paper's ±25°
    data = np.load(tmp_path / "out" / "trajectories.npz")
    assert np.degrees(np.abs(data["targets"][0, :, 3])).max() > 150


def test_observers_are_not_put_around_a_policy_that_has_its_own(tmp_path: Path, vehicle) -> None:
    """A policy trained with task.action.observers corrects its RPMs itself; wrapping it again
    would correct twice."""
    import dataclasses

    from quadcurr import load_policy
    from quadcurr.controllers.learned import LearnedPolicy
    from quadcurr.task.observers import ObserverSettings

    shipped = load_policy("paper")
    action = dataclasses.replace(shipped.header.action, observers=ObserverSettings())
    header = dataclasses.replace(shipped.header, action=action, vehicle=vehicle, control_dt=1 / 30)
    LearnedPolicy(shipped.weights, shipped.biases, header).save(tmp_path / "policy.npz")
    result = evaluate(tmp_path, "observers={}", f"policy={tmp_path / 'policy.npz'}")
    assert result.returncode != 0 and "drop observers=" in result.stderr and "Traceback" not in result.stderr


def test_the_old_ppo_observed_controller_warns_and_flies_as_ppo_with_observers(tmp_path: Path) -> None:
    common = ["scenario.trials=6", "sim.backend=vector", "dynamics=weak_motors", "policy=paper"]
    old = evaluate(tmp_path / "old", *common, "controller=ppo_observed", "controller.torque_tau=0.5")
    assert old.returncode == 0, old.stderr
    assert "FutureWarning: controller=ppo_observed is now controller=ppo observers=" in old.stderr
    new = evaluate(tmp_path / "new", *common, "observers={torque_tau: 0.5}")
    assert new.returncode == 0 and "FutureWarning" not in new.stderr, new.stderr
    rows = [pd.read_csv(tmp_path / run / "out" / "trials.csv") for run in ("old", "new")]
    pd.testing.assert_frame_equal(
        rows[0].drop(columns="controller", errors="ignore"), rows[1].drop(columns="controller", errors="ignore")
    )
    plain = evaluate(tmp_path / "plain", *common)  # without the correction the weak motors fly otherwise
    assert plain.returncode == 0, plain.stderr
    assert not pd.read_csv(tmp_path / "plain" / "out" / "trials.csv").equals(rows[1])


def test_the_old_trials_and_backend_keys_warn_and_do_what_the_new_ones_do(tmp_path: Path) -> None:
    old = evaluate(tmp_path / "old", "controller=pid", PID_VEHICLE, "trials=3", "backend=vector")
    assert old.returncode == 0, old.stderr
    assert "FutureWarning: trials= is now scenario.trials=" in old.stderr
    assert "FutureWarning: backend= is now sim.backend=" in old.stderr
    new = evaluate(tmp_path / "new", "controller=pid", PID_VEHICLE, "scenario.trials=3", "sim.backend=vector")
    assert new.returncode == 0 and "FutureWarning" not in new.stderr, new.stderr
    metrics = [json.loads((tmp_path / run / "out" / "metrics.json").read_text()) for run in ("old", "new")]
    assert metrics[0]["backend"] == metrics[1]["backend"] == "vector"
    assert metrics[0]["overall"] == metrics[1]["overall"] and metrics[0]["overall"]["trials"] == 3


@pytest.mark.parametrize(("old", "new"), [("trials=3", "scenario.trials=4"), ("backend=vector", "sim.backend=pybullet")])
def test_an_old_key_and_its_new_one_that_disagree_are_one_clear_error(tmp_path: Path, old: str, new: str) -> None:
    result = evaluate(tmp_path, "controller=pid", PID_VEHICLE, old, new)
    assert result.returncode == 2, result.stderr
    assert f"invalid config '{old.split('=')[0]}'" in result.stderr and "disagree" in result.stderr
    assert "Traceback" not in result.stderr
