"""The deployable controllers: the exported policy equals SB3's, the PID flies, inputs checked."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from domains import REGION_A
from omegaconf import OmegaConf
from stable_baselines3 import PPO

from quadcurr import load_policy
from quadcurr.controllers.pid import PIDController, PIDGains
from quadcurr.errors import ControllerInputError, PolicyLoadError
from quadcurr.evaluation.metrics import trial_metrics
from quadcurr.evaluation.rollout import draw_mismatch, fly
from quadcurr.sim import SimSettings, make_simulator
from quadcurr.task.dynamics import load_dynamics
from quadcurr.task.observation import observe
from quadcurr.task.observers import ObserverSettings, mixer_matrix
from quadcurr.training.runner import train
from quadcurr.vehicle import load_vehicle


@pytest.fixture(scope="module")
def smoke_run(tmp_path_factory) -> Path:
    """A finished (tiny) training run: three stages, each with final.zip and policy.npz."""
    from hydra import compose, initialize_config_module

    tmp = tmp_path_factory.mktemp("smoke")
    with initialize_config_module(config_module="quadcurr.conf", version_base="1.3"):
        cfg = compose("train", ["experiment=smoke", "curriculum.warmup=false", "progress=false", "mlflow.enabled=false"])
    train(cfg, tmp / "run", {})
    return tmp / "run"


def test_exported_policy_acts_exactly_like_the_sb3_model(smoke_run: Path) -> None:
    model = PPO.load(smoke_run / "3_omega3" / "final.zip", device="cpu")
    rng = np.random.default_rng(0)
    states = rng.uniform(-1, 1, (64, 12)) + np.array([0, 0, 1] + [0] * 9)
    targets = np.column_stack([rng.uniform(-1, 1, (64, 3)), rng.uniform(-np.pi, np.pi, 64)])
    for source in (
        smoke_run,
        smoke_run / "3_omega3",
        smoke_run / "3_omega3" / "final.zip",
        smoke_run / "3_omega3" / "policy.npz",
    ):
        policy = load_policy(source)
        actions = model.predict(observe(states, targets, policy.header.observation), deterministic=True)[0]
        expected = policy.header.hover_rpm * (1 + policy.header.action.scale * np.clip(actions, -1, 1))
        np.testing.assert_allclose(policy(states, targets), expected, rtol=1e-6)
    single = load_policy(smoke_run)(states[0], target=tuple(targets[0]))
    assert single.shape == (4,)


def test_policy_rejects_bad_states_and_files(smoke_run: Path, tmp_path: Path) -> None:
    policy = load_policy(smoke_run)
    with pytest.raises(ControllerInputError, match="NaN"):
        policy([0.0, 0.0, np.nan] + [0.0] * 9)
    with pytest.raises(ControllerInputError, match="shape"):
        policy(np.zeros(11))
    with pytest.raises(ControllerInputError, match="target"):
        policy(np.zeros(12), target=(0.0, 0.0, 1.0))
    with pytest.raises(PolicyLoadError, match="no policy at"):
        load_policy(tmp_path / "missing.zip")
    corrupt = tmp_path / "run" / "1_omega1" / "final.zip"
    corrupt.parent.mkdir(parents=True)
    corrupt.write_bytes(b"not a zip")
    with pytest.raises(PolicyLoadError, match="not a quadcurr checkpoint"):
        load_policy(corrupt)
    bad_npz = tmp_path / "policy.npz"
    bad_npz.write_bytes(b"garbage")
    with pytest.raises(PolicyLoadError, match="not a quadcurr policy"):
        load_policy(bad_npz)


HEAVY_MODULES = ("numba", "scipy", "torch", "gymnasium", "pybullet", "stable_baselines3", "mlflow", "hydra", "omegaconf")


def test_load_policy_imports_only_numpy() -> None:
    """A deployed policy (a ROS node, a notebook) must not JIT a simulator or load a learner:
    a fresh interpreter that loads the shipped policy and calls it once holds none of them."""
    script = (
        "import sys\n"
        "import numpy as np\n"
        "from quadcurr import load_policy\n"
        "policy = load_policy()\n"
        "rpm = policy(np.array([0.3, 0, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0.0]), target=(0, 0, 1, 0))\n"
        "assert rpm.shape == (4,) and np.all(np.isfinite(rpm))\n"
        f"print(sorted(m for m in {HEAVY_MODULES!r} if m in sys.modules))\n"
    )
    result = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, check=True)
    assert result.stdout.strip() == "[]", result.stdout


def test_the_shipped_policy_names_its_vehicle_and_converts_rpm_to_thrust() -> None:
    policy = load_policy("paper")
    cf2x = load_vehicle("cf2x")
    assert policy.vehicle == cf2x and policy.flies_at(1 / 30) and not policy.flies_at(1 / 120)
    assert policy.thrust(np.full(4, cf2x.hover_rpm)) == pytest.approx(np.full(4, cf2x.weight_per_motor), rel=1e-9)


def test_the_real_crazyflie_policy_ships_by_name_with_its_memory_and_observers(tmp_path: Path, monkeypatch) -> None:
    policy = load_policy("crazyflie")
    cf21 = load_vehicle("cf21")
    assert policy.vehicle == cf21 and policy.flies_at(1 / 30)
    assert policy.header.observation.action_history == 4 and policy.header.observation.integral_gain > 0
    assert policy.header.action.observers is not None
    assert policy.thrust(np.full(4, cf21.hover_rpm)) == pytest.approx(np.full(4, cf21.weight_per_motor), rel=1e-6)
    monkeypatch.chdir(tmp_path)
    (tmp_path / "crazyflie").mkdir()  # a folder of that name here is a path, not the shipped policy
    with pytest.raises(PolicyLoadError, match="holds no policy"):
        load_policy("crazyflie")


def test_mixer_reproduces_the_simulators_thrust_and_yaw_torque(vehicle) -> None:
    rpm = np.array([14000.0, 15000.0, 13000.0, 16000.0])
    force = 3.16e-10 * rpm**2  # cf2x: kf·rpm², km = 7.94e-12 N m/RPM²
    thrust, tau_x, tau_y, tau_z = mixer_matrix(vehicle) @ force
    assert thrust == pytest.approx(force.sum())
    assert tau_z == pytest.approx(7.94e-12 * (-(rpm[0] ** 2) + rpm[1] ** 2 - rpm[2] ** 2 + rpm[3] ** 2))
    # motors 2, 3 sit at +y: more thrust there rolls the drone positively about x
    assert tau_x == pytest.approx(0.028 * (-force[0] - force[1] + force[2] + force[3]))
    assert tau_y == pytest.approx(0.028 * (-force[0] + force[1] + force[2] - force[3]))


def test_pid_meets_the_spec_from_region_a(vehicle) -> None:
    settings = SimSettings(backend="vector")
    starts = REGION_A.sample(np.random.default_rng(3), 100)
    sim = make_simulator(vehicle, settings, 100)
    pid = PIDController(vehicle, PIDGains(), settings.dt)
    flights = fly(sim, pid, starts, np.tile([0.0, 0.0, 1.0, 0.0], (100, 1)), 240)
    results = trial_metrics(flights.t, flights.states, flights.targets)
    assert results["success"].mean() >= 0.9
    assert np.median(results["pos_error_m"]) < 0.01


def test_pid_tracks_any_yaw_and_rejects_nan(vehicle) -> None:
    settings = SimSettings(backend="vector")
    sim = make_simulator(vehicle, settings, 4)
    yaws = np.radians([-179.0, -90.0, 120.0, 179.0])
    targets = np.column_stack([np.full(4, 0.5), np.full(4, -0.5), np.full(4, 1.5), yaws])
    starts = np.zeros((4, 12))
    starts[:, 2] = 1.0
    pid = PIDController(vehicle, PIDGains(), settings.dt)
    flights = fly(sim, pid, starts, targets, 240)
    results = trial_metrics(flights.t, flights.states, flights.targets)
    assert results["success"].all(), results
    with pytest.raises(ControllerInputError):
        pid(np.full(12, np.inf), (0.0, 0.0, 1.0, 0.0))


def test_shipping_a_run_writes_policy_config_provenance_and_evaluation(smoke_run: Path, tmp_path: Path) -> None:
    import json

    from quadcurr.pretrained.ship import ship

    ship(smoke_run, tmp_path, {"metrics.json": 3})
    assert {p.name for p in tmp_path.iterdir()} >= {
        "policy.npz",
        "config.yaml",
        "summary.json",
        "provenance.json",
        "metrics.json",
    }
    metrics = json.loads((tmp_path / "metrics.json").read_text())
    assert metrics["backend"] == "pybullet" and metrics["overall"]["trials"] == 3
    provenance = json.loads((tmp_path / "provenance.json").read_text())
    assert provenance["seed"] == 0 and provenance["trained_at_commit"]
    np.testing.assert_array_equal(load_policy(tmp_path / "policy.npz").weights[0], load_policy(smoke_run).weights[0])


def test_the_disturbance_observer_cancels_weak_motors_and_a_steady_force(composer, vehicle) -> None:
    """10 % less thrust and 0.015 N on every axis: the plain PID hovers centimetres off, the
    one with the observer meets the spec. (With 0.03 N a 12° tilt limit leaves little to fly
    with: holding against the force alone takes 9°.)"""
    ranges = load_dynamics(
        composer("evaluate", ["dynamics.thrust_scale=0.9", "dynamics.external_force_N=0.015"]).dynamics, "dynamics"
    )
    mismatch = draw_mismatch(ranges, 20, 0, 240, load_vehicle())
    settings = SimSettings(backend="vector")
    starts = REGION_A.sample(np.random.default_rng(5), 20)
    targets = np.tile([0.0, 0.0, 1.0, 0.0], (20, 1))
    results = {}
    for tau in (None, 0.3):
        pid = PIDController(vehicle, PIDGains(disturbance_tau=tau), settings.dt)
        flights = fly(make_simulator(vehicle, settings, 20), pid, starts, targets, 240, mismatch=mismatch)
        results[tau] = trial_metrics(flights.t, flights.states, flights.targets)
    assert results[None]["success"].mean() == 0 and np.median(results[None]["pos_error_m"]) > 0.05
    assert results[0.3]["success"].mean() >= 0.9 and np.median(results[0.3]["pos_error_m"]) < 0.005


def test_the_torque_observer_cancels_unequal_motors(composer, vehicle) -> None:
    """Each motor's thrust coefficient drawn in ±10 %: a steady roll, pitch and yaw torque. The
    robust PID without the angular observer leaves a tilt and yaw offset that its integrators
    remove too slowly for most drones; with it nearly every drone meets the spec."""
    cfg = composer("evaluate", ["controller=pid_observers", "dynamics=nominal", "dynamics.thrust_scale=[0.9,1.1]"])
    mismatch = draw_mismatch(load_dynamics(cfg.dynamics, "dynamics"), 30, 0, 240, load_vehicle())
    gains = {k: v for k, v in OmegaConf.to_container(cfg.controller).items() if k != "name"}
    settings = SimSettings(backend="vector")
    starts = REGION_A.sample(np.random.default_rng(7), 30)
    targets = np.tile([0.0, 0.0, 1.0, 0.0], (30, 1))
    success = {}
    for tau in (None, 0.1):
        pid = PIDController(vehicle, PIDGains(**{**gains, "torque_disturbance_tau": tau}), settings.dt)
        flights = fly(make_simulator(vehicle, settings, 30), pid, starts, targets, 240, mismatch=mismatch)
        success[tau] = trial_metrics(flights.t, flights.states, flights.targets)["success"].mean()
    assert success[None] <= 0.5 and success[0.1] >= 0.9, success


def test_observers_let_the_nominal_policy_hold_thrust_and_weight_offsets(composer, vehicle) -> None:
    """The shipped policy (trained on the model, ±5 % RPM) cannot make up 10 % less thrust
    or 20 % more mass; with the observers correcting its commands it meets the spec."""
    settings = SimSettings(backend="vector")
    starts = REGION_A.sample(np.random.default_rng(3), 20)
    targets = np.tile([0.0, 0.0, 1.0, 0.0], (20, 1))
    for corner in ("dynamics.thrust_scale=0.9", "dynamics.mass_scale=1.2"):
        mismatch = draw_mismatch(load_dynamics(composer("evaluate", [corner]).dynamics, "dynamics"), 20, 0, 240, load_vehicle())
        success = {}
        for observed in (False, True):
            policy = load_policy("paper")
            controller = policy.with_correction(ObserverSettings(), vehicle, settings.dt) if observed else policy
            flights = fly(make_simulator(vehicle, settings, 20), controller, starts, targets, 240, mismatch=mismatch)
            success[observed] = trial_metrics(flights.t, flights.states, flights.targets)["success"].mean()
        assert success[False] == 0 and success[True] >= 0.9, (corner, success)


def test_a_correction_goes_on_a_policy_once_and_at_its_own_rate(vehicle, synthetic_policy) -> None:
    corrected = load_policy("paper").with_correction(ObserverSettings(), vehicle, 1 / 30)
    assert corrected.name == "ppo_observed" and corrected.header.vehicle == vehicle
    with pytest.raises(PolicyLoadError, match="corrects its RPMs itself"):
        corrected.with_correction(ObserverSettings(), vehicle, 1 / 30)
    with_memory = synthetic_policy("heading", memory=True)  # integrates over 1/30 s
    with pytest.raises(PolicyLoadError, match="runs every"):
        with_memory.with_correction(ObserverSettings(), vehicle, 1 / 60)
