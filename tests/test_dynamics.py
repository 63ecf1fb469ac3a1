"""The ``dynamics`` group: ranges validated by key, draws inside them and reproducible, the
task drawing one perturbation per episode, noise only on what the policy sees, and the
policy's memory the same in training and deployment."""

from __future__ import annotations

import contextlib
import json
from dataclasses import asdict
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from test_evaluate import evaluate

from quadcurr.configtools import build
from quadcurr.controllers.learned import LearnedPolicy, header_from
from quadcurr.controllers.loading import header_for
from quadcurr.envs.vec_env import QuadVecEnv
from quadcurr.errors import ConfigError
from quadcurr.evaluation.rollout import draw_mismatch, fly
from quadcurr.sim import SimSettings, make_simulator
from quadcurr.sim.perturbation import Perturbation
from quadcurr.sim.rotations import wrap_angle
from quadcurr.task.actions import ActionSettings
from quadcurr.task.domains import InitDomain, PositionRegion
from quadcurr.task.dynamics import load_dynamics
from quadcurr.task.observation import LiftModel, ObservationSettings, PolicyMemory
from quadcurr.task.observers import MotorCorrection, ObserverSettings
from quadcurr.task.settings import TaskSettings
from quadcurr.training import stage as stage_module
from quadcurr.training.curriculum import load_plan
from quadcurr.vehicle import Vehicle, load_vehicle

NEAR = InitDomain(position=PositionRegion("cylinder", (0.0, 0.0, 1.0), radius=0.3, height=0.3), yaw_deg=(-180, 180))


def stress(composer, *overrides: str):
    return load_dynamics(composer("train", ["dynamics=stress", *overrides]).dynamics, "dynamics")


def test_draws_stay_inside_their_ranges_and_follow_the_seed(composer) -> None:
    ranges = stress(composer)
    p = ranges.sample(np.random.default_rng(0), 5000, 240, load_vehicle())
    ratio = p.torque_scale / p.thrust_scale  # the drone's torque-to-thrust draw, the same for its four motors
    np.testing.assert_allclose(ratio, np.repeat(ratio[:, :1], 4, axis=1), rtol=1e-12)
    for name, values in [
        ("mass_scale", p.mass_scale),
        ("inertia_scale", p.inertia_scale),
        ("thrust_scale", p.thrust_scale),
        ("torque_scale", ratio),
        ("motor_tau_up_s", p.motor_tau_up_s),
        ("motor_tau_down_s", p.motor_tau_down_s),
        ("external_force_N", p.external_force_N),
    ]:
        lo, hi = getattr(ranges, name)
        assert lo <= values.min() and values.max() <= hi, name
        assert values.max() - values.min() > 0.9 * (hi - lo), f"{name} does not span its range"
    assert p.latency_steps.min() == 0 and p.latency_steps.max() == round(0.04 * 240)
    assert len(np.unique(p.thrust_scale[:, 0] - p.thrust_scale[:, 1])) > 1000, "every motor draws its own"
    again = ranges.sample(np.random.default_rng(0), 5000, 240, load_vehicle())
    np.testing.assert_array_equal(p.thrust_scale, again.thrust_scale)


def test_spread_shrinks_every_range_towards_the_model(composer) -> None:
    half = stress(composer, "dynamics.spread=0.5")
    assert half.effective("mass_scale") == pytest.approx((0.95, 1.1)) and half.effective("latency_s") == pytest.approx(
        (0.0, 0.02)
    )
    assert half.noise.attitude_rad == pytest.approx(0.01)
    assert stress(composer, "dynamics.spread=0").is_nominal


def test_a_single_number_fixes_a_value(composer) -> None:
    ranges = stress(composer, "dynamics.thrust_scale=0.9", "dynamics.latency_s=0.02")
    assert ranges.thrust_scale == (0.9, 0.9) and ranges.latency_s == (0.02, 0.02)
    assert set(ranges.sample(np.random.default_rng(1), 10, 240, load_vehicle()).latency_steps) == {5}


def test_a_nominal_share_of_the_drones_flies_the_model_itself(composer) -> None:
    ranges = stress(composer)
    shared = stress(composer, "dynamics.nominal_share=0.3")
    p = shared.sample(np.random.default_rng(0), 5000, 240, load_vehicle())
    at_model = (p.motor_tau_up_s == 0) & (p.latency_steps == 0)
    assert 0.27 < at_model.mean() < 0.33
    nominal = Perturbation.nominal(int(at_model.sum()), load_vehicle())
    for name in ("mass_scale", "inertia_scale", "thrust_scale", "torque_scale", "motor_tau_down_s", "external_force_N"):
        np.testing.assert_array_equal(getattr(p, name)[at_model], getattr(nominal, name), err_msg=name)
    # The others are the draws without a share, drone for drone (the share draws after them).
    plain = ranges.sample(np.random.default_rng(0), 5000, 240, load_vehicle())
    np.testing.assert_array_equal(p.thrust_scale[~at_model], plain.thrust_scale[~at_model])
    np.testing.assert_array_equal(p.latency_steps[~at_model], plain.latency_steps[~at_model])


def test_a_vertex_share_of_the_drones_draws_every_value_at_an_end_of_its_range(composer) -> None:
    vehicle = load_vehicle()

    def realistic(*overrides: str):
        return load_dynamics(composer("train", ["dynamics=realistic", *overrides]).dynamics, "dynamics")

    shared = realistic("dynamics.vertex_share=0.4")
    p = shared.sample(np.random.default_rng(0), 5000, 240, vehicle)
    mass_lo, mass_hi = shared.effective("mass_scale")
    at_vertex = np.isin(p.mass_scale, (mass_lo, mass_hi))
    assert 0.37 < at_vertex.mean() < 0.43
    up_lo, up_hi = shared.effective("motor_tau_up_s", vehicle.motor_tau_up_s)
    assert set(np.unique(p.motor_tau_up_s[at_vertex])) == {up_lo, up_hi}, "each end is drawn"
    steps = np.rint(np.array(shared.effective("latency_s")) * 240)
    assert set(np.unique(p.latency_steps[at_vertex])) == set(steps)
    force = shared.effective("external_force_N")
    assert np.isin(p.external_force_N[at_vertex], force).all()
    assert np.isin(p.inertia_scale[at_vertex], shared.effective("inertia_scale")).all()
    # A motor's thrust is its own end times the drone's common end; its torque follows it.
    thrust = np.outer(shared.effective("common_thrust_scale"), shared.effective("thrust_scale")).ravel()
    np.testing.assert_allclose(np.sort(np.unique(p.thrust_scale[at_vertex].round(12))), np.sort(thrust.round(12)))
    torque = p.torque_scale[at_vertex] / p.thrust_scale[at_vertex]
    np.testing.assert_allclose(np.unique(torque.round(12)), np.round(shared.effective("torque_scale"), 12))
    # The others are the draws without a share, drone for drone (the share draws after them).
    plain = realistic().sample(np.random.default_rng(0), 5000, 240, vehicle)
    np.testing.assert_array_equal(p.thrust_scale[~at_vertex], plain.thrust_scale[~at_vertex])
    np.testing.assert_array_equal(p.latency_steps[~at_vertex], plain.latency_steps[~at_vertex])
    # Nearer end: a vertex drone keeps the side of the box its uniform draw fell on.
    np.testing.assert_array_equal(p.mass_scale[at_vertex] == mass_hi, plain.mass_scale[at_vertex] >= (mass_lo + mass_hi) / 2)


def test_a_spec_check_on_the_training_draws_flies_them_without_the_vertex_share(composer, monkeypatch) -> None:
    class Drawn(Exception):
        pass

    def drawn(dynamics, *args, **kwargs):
        raise Drawn(dynamics)

    monkeypatch.setattr(stage_module, "draw_mismatch", drawn)
    spec = "budget.stop.spec={every: 2048, trials: 8, seconds: 2.0, success_rate: 0.98, keep_best: false}"
    plan = load_plan(composer("train", ["experiment=smoke", spec, "dynamics=realistic", "dynamics.vertex_share=0.5"]))
    stage = plan.stages[-1]
    assert stage.dynamics.vertex_share == 0.5 and not stage.check_dynamics
    with pytest.raises(Drawn) as info:
        stage_module.spec_success_rate(plan, stage, policy=None)
    assert info.value.args[0] == stage.dynamics.uniform and info.value.args[0].vertex_share == 0.0


@pytest.mark.parametrize(
    ("override", "key"),
    [
        ("dynamics.motor_tau_up_s=-0.1", "dynamics.motor_tau_up_s"),
        ("dynamics.thrust_scale=0", "dynamics.thrust_scale"),
        ("dynamics.mass_scale=[1.2,0.9]", "dynamics.mass_scale"),
        ("dynamics.latency_s=5.0", "dynamics.latency_s"),
        ("+curriculum.stages.omega3.dynamics.latency_s=6.0", "curriculum.stages.omega3.dynamics.latency_s"),
        ("dynamics.observation_noise.position_m=-1", "dynamics.observation_noise.position_m"),
        ("+dynamics.wind=1", "dynamics.wind"),
        ("dynamics.spread=1.5", "dynamics.spread"),
        ("dynamics.nominal_share=1", "dynamics.nominal_share"),
        ("dynamics.vertex_share=1.5", "dynamics.vertex_share"),
    ],
)
def test_bad_dynamics_fail_before_training_naming_the_key(composer, override: str, key: str) -> None:
    with pytest.raises(ConfigError) as info:
        load_plan(composer("train", ["dynamics=stress", override]))
    assert info.value.key == key


def task_env(vehicle: Vehicle, dynamics, observation: ObservationSettings | None = None, seed: int = 0) -> QuadVecEnv:
    task = TaskSettings(observation=observation or ObservationSettings(kind="heading", clip_position=0.3))
    return QuadVecEnv(16, vehicle, SimSettings(), task, NEAR, seed, dynamics)


def test_every_episode_draws_its_own_perturbation(composer, vehicle: Vehicle) -> None:
    env = task_env(vehicle, stress(composer))
    env.reset()
    first = env.task.sim._mass.copy()
    assert len(np.unique(first)) == 16
    lo, hi = stress(composer).mass_scale
    assert np.all((first >= vehicle.mass * lo) & (first <= vehicle.mass * hi))
    env.task.reset(np.array([3]))
    second = env.task.sim._mass
    assert second[3] != first[3] and np.array_equal(np.delete(second, 3), np.delete(first, 3))


def test_nominal_dynamics_draw_nothing(composer, vehicle: Vehicle) -> None:
    nominal = load_dynamics(composer("train").dynamics, "dynamics")
    runs = []
    for dynamics in (None, nominal):
        env = task_env(vehicle, dynamics)
        obs = [env.reset()]
        actions = np.random.default_rng(2).uniform(-1, 1, (30, 16, 4))
        obs += [env.step(a)[0] for a in actions]
        runs.append(np.array(obs))
    np.testing.assert_array_equal(runs[0], runs[1])


def test_noise_reaches_the_observation_only(composer, vehicle: Vehicle) -> None:
    """With noise alone, the flight and its reward are the noise-free ones; only what the
    policy observes differs, by about the configured standard deviation."""
    noisy = stress(
        composer,
        "dynamics.mass_scale=1",
        "dynamics.inertia_scale=1",
        "dynamics.thrust_scale=1",
        "dynamics.torque_scale=1",
        "dynamics.motor_tau_up_s=null",
        "dynamics.motor_tau_down_s=null",
        "dynamics.latency_s=0",
        "dynamics.external_force_N=0",
    )
    assert not noisy.perturbs_dynamics and not noisy.is_nominal
    relative = ObservationSettings(kind="relative")  # the position error as is: its noise alone
    clean_env, noisy_env = task_env(vehicle, None, relative), task_env(vehicle, noisy, relative)
    clean_obs, noisy_obs = clean_env.reset(), noisy_env.reset()
    diffs = [noisy_obs[:, :3] - clean_obs[:, :3]]
    for a in np.random.default_rng(0).uniform(-0.3, 0.3, (20, 16, 4)):
        clean = clean_env.task.step(a)
        rough = noisy_env.task.step(a)
        np.testing.assert_array_equal(clean.states, rough.states)
        np.testing.assert_array_equal(clean.reward, rough.reward)
        diffs.append(rough.obs[:, :3] - clean.obs[:, :3])
    assert np.std(np.concatenate(diffs)) == pytest.approx(0.002, rel=0.2)


def test_the_integral_and_the_previous_action_by_hand() -> None:
    settings = ObservationSettings(kind="heading", clip_position=0.3, integral_gain=10.0, integral_limit=0.05, action_history=1)
    memory = PolicyMemory(settings, 1, dt=0.1)
    state = np.zeros((1, 12))
    state[0, :3] = (0.0, 0.2, 1.0)  # 20 cm off in y, facing +y (yaw 90°)
    state[0, 5] = np.pi / 2
    target = np.array([[0.0, 0.0, 1.0, np.radians(80.0)]])  # 10° of yaw error
    first = memory.observe(state, target)
    assert first.shape == (1, 13 + 4 + 4)
    # world integral (0, 0.02, 0) seen from a heading of 90°: straight ahead (+x of the body)
    np.testing.assert_allclose(first[0, 13:17], [10 * 0.02, 0.0, 0.0, 10 * np.radians(10.0) * 0.1], atol=1e-6)
    np.testing.assert_array_equal(first[0, 17:], 0.0)
    memory.record(np.array([[0.5, -2.0, 0.0, 1.0]]))
    for _ in range(5):
        last = memory.observe(state, target)
    np.testing.assert_allclose(last[0, 13:17], [10 * 0.05, 0.0, 0.0, 10 * 0.05], atol=1e-6)  # capped at the limit
    np.testing.assert_array_equal(last[0, 17:], [0.5, -1.0, 0.0, 1.0])  # as executed: clipped
    memory.reset()
    np.testing.assert_allclose(memory.observe(state, target)[0, 13:16], [0.2, 0.0, 0.0], atol=1e-6)


def test_the_action_history_keeps_the_last_actions_newest_first_per_drone() -> None:
    memory = PolicyMemory(ObservationSettings(kind="relative", action_history=3), 2, dt=0.1)
    states, targets = np.zeros((2, 12)), np.zeros((2, 4))
    assert memory.observe(states, targets).shape == (2, 12 + 12)
    for step in (1.0, 2.0, 3.0, 4.0):  # drone 0 takes 0.1·step on every motor, drone 1 its negative
        memory.record(np.array([[0.1 * step] * 4, [-0.1 * step] * 4]))
    observed = memory.observe(states, targets)[:, 12:]
    np.testing.assert_allclose(observed[0], np.repeat([0.4, 0.3, 0.2], 4), atol=1e-7)  # the oldest dropped
    np.testing.assert_allclose(observed[1], -np.repeat([0.4, 0.3, 0.2], 4), atol=1e-7)
    np.testing.assert_allclose(memory.previous_action[0], 0.4, atol=1e-7)  # what the reward's action change uses
    memory.reset(np.array([1]))  # one drone's episode ends: its history only
    observed = memory.observe(states, targets)[:, 12:]
    np.testing.assert_array_equal(observed[1], 0.0)
    np.testing.assert_allclose(observed[0], np.repeat([0.4, 0.3, 0.2], 4), atol=1e-7)


def test_the_rate_history_keeps_the_observed_rates_newest_first_per_drone() -> None:
    """Each step appends the angular velocities the state part showed at the steps before
    (heading frame: as rotated then), and this step's enter it only after: a drone at rest
    after spinning sees its last rates, a reset one sees zeros."""
    settings = ObservationSettings(kind="heading", action_history=1, rate_history=2)
    memory = PolicyMemory(settings, 2, dt=0.1)
    states, targets = np.zeros((2, 12)), np.zeros((2, 4))
    states[1, 5] = np.pi / 2  # drone 1 faces +y: its world x rate is seen along the body's -y
    assert settings.blocks[-1] == ("previous_rates", 6) and settings.dim == 13 + 4 + 6
    for rate in (1.0, 2.0, 3.0):
        states[:, 9] = rate
        observed = memory.observe(states, targets)[:, -6:]
    np.testing.assert_allclose(observed[0], [2.0, 0.0, 0.0, 1.0, 0.0, 0.0], atol=1e-6)  # the steps before, not this one
    np.testing.assert_allclose(observed[1], [0.0, -2.0, 0.0, 0.0, -1.0, 0.0], atol=1e-6)
    memory.reset(np.array([1]))
    observed = memory.observe(states[1:], targets[1:], np.array([1]))[:, -6:]
    np.testing.assert_array_equal(observed, 0.0)
    np.testing.assert_allclose(memory.observe(states, targets)[1, -6:], [0.0, -3.0, 0.0, 0.0, 0.0, 0.0], atol=1e-6)


def test_a_bad_rate_history_is_refused_by_key() -> None:
    with pytest.raises(ConfigError, match="0 or more") as info:
        build(ObservationSettings, {"kind": "relative", "rate_history": -2}, "task.observation")
    assert info.value.key == "task.observation.rate_history"


def test_a_bad_action_history_is_refused_by_key() -> None:
    with pytest.raises(ConfigError, match="0 or more") as info:
        build(ObservationSettings, {"kind": "relative", "action_history": -1}, "task.observation")
    assert info.value.key == "task.observation.action_history"


@pytest.mark.parametrize(
    "old, new",
    [
        ({"previous_action": True}, 1),
        ({"previous_action": True, "action_history": 4}, 4),
        ({"previous_action": False, "action_history": 1}, 0),  # the old default pair
        ({"previous_action": None, "action_history": 3}, 3),  # the key kept unset in conf/task/paper.yaml
    ],
)
def test_the_old_previous_action_key_warns_and_means_its_action_history(old: dict, new: int) -> None:
    expect = pytest.warns(FutureWarning, match="previous_action is now task.observation.action_history")
    with expect if old["previous_action"] is not None else contextlib.nullcontext():
        settings = build(ObservationSettings, {"kind": "relative", **old}, "task.observation")
    assert settings == build(ObservationSettings, {"kind": "relative", "action_history": new}, "task.observation")


def test_the_old_previous_action_key_and_a_history_that_disagree_are_refused() -> None:
    with pytest.raises(ConfigError, match="give action_history alone") as info, pytest.warns(FutureWarning):
        build(ObservationSettings, {"kind": "relative", "previous_action": False, "action_history": 4}, "task.observation")
    assert info.value.key == "task.observation.previous_action"


def test_the_attitude_filter_by_hand() -> None:
    """τ = 2·dt: each step halves the distance to the measurement; the yaw crosses ±π the short
    way; a reset drone starts from its next measurement, the other keeps its filter."""
    memory = PolicyMemory(ObservationSettings(kind="relative", attitude_filter_tau=0.2), 2, dt=0.1)
    states, targets = np.zeros((2, 12)), np.zeros((2, 4))
    states[:, 3] = 0.2  # roll
    states[:, 5] = 3.0  # yaw
    np.testing.assert_allclose(memory.observe(states, targets)[:, [3, 5]], [[0.2, 3.0]] * 2, atol=1e-6)
    states[:, 3], states[:, 5] = 0.0, -3.1  # 0.183 rad on from 3.0, across π
    np.testing.assert_allclose(memory.observe(states, targets)[:, [3, 5]], [[0.1, 3.0 + 0.5 * (2 * np.pi - 6.1)]] * 2, atol=1e-6)
    memory.reset(np.array([1]))
    observed = memory.observe(states, targets)
    np.testing.assert_allclose(observed[0, [3, 5]], [0.05, 3.0 + 0.75 * (2 * np.pi - 6.1)], atol=1e-6)
    np.testing.assert_allclose(observed[1, [3, 5]], [0.0, -3.1], atol=1e-6)
    np.testing.assert_array_equal(states[:, 3], 0.0)  # the caller's states are left as measured
    with pytest.raises(ConfigError, match="attitude_filter_tau"):
        build(ObservationSettings, {"kind": "relative", "attitude_filter_tau": 0.0}, "task.observation")


def test_the_complementary_attitude_filter_turns_with_the_rates_and_averages_the_noise() -> None:
    """Predicting with the observed rates, the filter follows a steady turn exactly (a
    low-pass lags it), averages white noise on the measured attitude down, and is refused
    without a gain to correct with."""
    dt, steps, n = 1 / 30, 90, 400
    rates_filter = PolicyMemory(
        ObservationSettings(kind="relative", attitude_filter_tau=dt / 0.1, attitude_filter_rates=True), n, dt
    )
    low_pass = PolicyMemory(ObservationSettings(kind="relative", attitude_filter_tau=dt / 0.1), n, dt)
    rng = np.random.default_rng(0)
    states, targets = np.zeros((n, 12)), np.zeros((n, 4))
    states[:, 11] = 0.5  # yawing at 0.5 rad/s, level: the yaw rate is the world z rate
    errors = {"rates": [], "low-pass": [], "measured": []}
    for step in range(steps):
        truth = np.array([0.0, 0.0, wrap_angle(0.5 * dt * step)])
        noisy = states.copy()
        noisy[:, 3:6] = truth + rng.normal(0.0, 0.02, (n, 3))
        for name, memory in (("rates", rates_filter), ("low-pass", low_pass)):
            errors[name].append(wrap_angle(memory.observe(noisy, targets)[:, 3:6] - truth))
        errors["measured"].append(noisy[:, 3:6] - truth)
    settled = {name: np.array(e[30:]) for name, e in errors.items()}
    assert abs(settled["rates"][..., 2].mean()) < 1e-3  # no lag behind the turn
    assert settled["low-pass"][..., 2].mean() < -0.1  # 0.5 rad/s · (τ − dt) behind
    measured_std = settled["measured"].std()
    assert 0.018 < measured_std < 0.022
    assert settled["rates"].std() < 0.3 * measured_std  # √(k / (2 − k)) = 0.23 for k = 0.1
    with pytest.raises(ConfigError, match="attitude_filter_tau too") as info:
        build(ObservationSettings, {"kind": "relative", "attitude_filter_rates": True}, "task.observation")
    assert info.value.key == "task.observation.attitude_filter_rates"


def test_the_disturbance_estimate_by_hand() -> None:
    """Level, at rest, then a step with 10 % more RPM than hover: the model expects
    10·(1.1² − 1) = 2.1 m/s² up; the drone gained (0.1, 0, 0.1) m/s in 0.1 s, so the
    unexplained acceleration is (1, 0, −1.1) m/s² (τ = dt: the estimate is the last residual)."""
    lift = LiftModel(gravity=10.0, hover_rpm=1000.0, max_rpm=2000.0, action=ActionSettings(scale=0.2))
    for kind, expected in (("relative", [0.1, 0.0, -0.11]), ("heading", [0.0, -0.1, -0.11])):
        memory = PolicyMemory(ObservationSettings(kind=kind, disturbance_tau=0.1), 1, dt=0.1, lift=lift)
        state = np.zeros((1, 12))
        state[0, :3] = (0.0, 0.0, 1.0)
        state[0, 5] = 0.0 if kind == "relative" else np.pi / 2  # heading: world +x is the body's −y
        target = np.array([[0.0, 0.0, 1.0, state[0, 5]]])
        np.testing.assert_array_equal(memory.observe(state, target)[0, -3:], 0.0)  # nothing to compare yet
        memory.record(np.full((1, 4), 0.5))
        state[0, 6:9] = (0.1, 0.0, 0.1)
        np.testing.assert_allclose(memory.observe(state, target)[0, -3:], expected, atol=1e-6)
        memory.reset()
        np.testing.assert_array_equal(memory.observe(state, target)[0, -3:], 0.0)
    with pytest.raises(ValueError, match="lift model"):
        PolicyMemory(ObservationSettings(kind="relative", disturbance_tau=0.1), 1, dt=0.1)


def test_the_deployed_policy_remembers_exactly_as_in_training(vehicle: Vehicle) -> None:
    """A policy with memory flown by the evaluator (LearnedPolicy, its own memory) takes the
    very actions it takes in the training env (the task's memory), step for step."""
    settings = ObservationSettings(
        kind="heading",
        clip_position=0.3,
        integral_gain=10.0,
        action_history=1,
        disturbance_tau=0.3,
        attitude_filter_tau=0.1,
    )
    task = TaskSettings(observation=settings, episode_s=2.0)
    rng = np.random.default_rng(5)
    dims = [settings.dim, 32, 4]
    weights = [rng.normal(0, 0.5, (dims[i + 1], dims[i])) for i in range(2)]
    biases = [rng.normal(0, 0.1, dims[i + 1]) for i in range(2)]
    policy = LearnedPolicy(weights, biases, header_for(task, vehicle, "tanh", True, SimSettings().dt))
    env = QuadVecEnv(8, vehicle, SimSettings(), task, NEAR, seed=3)
    obs = env.reset()
    starts = env.task.states.copy()
    trained = []
    for _ in range(40):
        actions = policy.actions(obs)
        trained.append(actions)
        obs = env.task.step(actions).obs
    flights = fly(make_simulator(vehicle, SimSettings(), 8), policy, starts, np.tile([0.0, 0.0, 1.0, 0.0], (8, 1)), 40)
    rpm = vehicle.hover_rpm * (1 + task.action.scale * np.array(trained))
    np.testing.assert_allclose(flights.rpms[:, :40].transpose(1, 0, 2), rpm, rtol=1e-6)


def test_mismatch_draws_are_per_flight_and_reproducible(composer) -> None:
    ranges = stress(composer)
    a, b = draw_mismatch(ranges, 12, 7, 240, load_vehicle()), draw_mismatch(ranges, 12, 7, 240, load_vehicle())
    assert a is not None and b is not None
    np.testing.assert_array_equal(a.perturbation.thrust_scale, b.perturbation.thrust_scale)
    np.testing.assert_array_equal(a.observation_noise(5), b.observation_noise(5))
    part = a.subset(np.array([4, 5]))
    np.testing.assert_array_equal(part.observation_noise(5), a.observation_noise(5)[4:6])  # batching changes nothing
    other = draw_mismatch(ranges, 12, 8, 240, load_vehicle())
    assert not np.array_equal(a.perturbation.thrust_scale, other.perturbation.thrust_scale)
    assert draw_mismatch(load_dynamics(composer("train").dynamics, "dynamics"), 12, 7, 240, load_vehicle()) is None


def evaluate_cli(tmp_path: Path, *overrides: str):
    return evaluate(tmp_path, "sim.backend=vector", *overrides)


def test_scenario_mismatch_reports_success_per_perturbation_bin(tmp_path: Path) -> None:
    result = evaluate_cli(tmp_path, "scenario=mismatch", "controller=pid", "scenario.trials=12", "seed=4")
    assert result.returncode == 0, result.stderr
    metrics = json.loads((tmp_path / "out" / "metrics.json").read_text())
    rows = pd.read_csv(tmp_path / "out" / "trials.csv")
    assert metrics["scenario"] == "mismatch" and metrics["dynamics"]["name"] == "realistic"
    assert len(rows) == 12 and rows["mass_scale"].between(0.9, 1.1).all() and rows["latency_ms"].between(0, 20).all()
    for name, bins in metrics["perturbations"].items():
        assert sum(b["trials"] for b in bins) == 12, name
        counted = [(rows[name] >= b["from"]) & (rows[name] <= b["to"]) for b in bins]
        assert all(c.sum() >= b["trials"] for c, b in zip(counted, bins))
    assert (tmp_path / "out" / "mismatch.png").exists()


def test_a_fixed_perturbation_applies_to_every_trial(tmp_path: Path) -> None:
    result = evaluate_cli(tmp_path, "controller=pid", "scenario.trials=6", "dynamics.thrust_scale=0.9", "dynamics.latency_s=0.02")
    assert result.returncode == 0, result.stderr
    rows = pd.read_csv(tmp_path / "out" / "trials.csv")
    np.testing.assert_allclose(rows["thrust_scale_mean"], 0.9)
    np.testing.assert_allclose(rows["latency_ms"], 1000 * round(0.02 * 240) / 240)
    refused = evaluate_cli(tmp_path / "x", "scenario=mismatch", "controller=pid", "dynamics.thrust_scale=0.9")
    assert refused.returncode == 2 and "invalid config 'dynamics'" in refused.stderr
    too_late = evaluate_cli(tmp_path / "y", "controller=pid", "dynamics.latency_s=9")
    assert too_late.returncode == 2 and "dynamics.latency_s" in too_late.stderr


def test_the_integral_holds_outside_its_zone() -> None:
    settings = ObservationSettings(kind="relative", integral_gain=1.0, integral_limit=1.0, integral_zone=0.1)
    memory = PolicyMemory(settings, 2, dt=0.5)
    states = np.zeros((2, 12))
    states[:, 2] = 1.0
    states[0, 0], states[1, 0] = 0.05, 0.5  # 5 cm (inside) and 50 cm (outside) off in x
    obs = memory.observe(states, np.tile([0.0, 0.0, 1.0, 0.0], (2, 1)))
    np.testing.assert_allclose(obs[:, 12], [0.025, 0.0], atol=1e-7)


def test_a_target_that_jumps_past_the_zone_clears_the_integral_and_a_nearby_one_does_not() -> None:
    """The next waypoint starts a new approach with a fresh integral, as every training episode
    did; a setpoint moved by less than the zone in a step (a slow trajectory) keeps it."""
    zoned = ObservationSettings(kind="relative", integral_gain=1.0, integral_limit=1.0, integral_zone=0.1)
    memory = PolicyMemory(zoned, 3, dt=0.5)
    states = np.zeros((3, 12))
    states[:, 2], states[:, 0] = 1.0, 0.05  # 5 cm off in x: inside the zone
    target = np.tile([0.0, 0.0, 1.0, 0.0], (3, 1))
    for _ in range(2):
        memory.observe(states, target)
    np.testing.assert_allclose(memory.integral[:, 0], 0.05)  # 2 steps × 0.05 m × 0.5 s
    moved = target.copy()
    moved[1, 0] = 0.09  # less than the zone: kept
    moved[2, 0] = 1.5  # past it: cleared, and the drone is now far outside the new zone
    memory.observe(states, moved)
    np.testing.assert_allclose(memory.integral[:, 0], [0.075, 0.05 - 0.04 * 0.5, 0.0])
    unzoned = PolicyMemory(ObservationSettings(kind="relative", integral_gain=1.0, integral_limit=1.0), 1, dt=0.5)
    unzoned.observe(states[:1], target[:1])
    unzoned.observe(states[:1], moved[2:])  # without a zone it integrates everywhere and unwinds itself
    np.testing.assert_allclose(unzoned.integral[0, 0], 0.025 + 0.5 * (0.05 - 1.5))
    memory.reset()
    memory.observe(states, moved)  # a reset forgets the last target: nothing to clear
    np.testing.assert_allclose(memory.integral[:, 0], [0.025, -0.04 * 0.5, 0.0])


def test_trainings_final_evaluation_under_mismatch_draws_its_held_out_ranges(composer) -> None:
    plan = load_plan(composer("train", ["scenario@evaluation.scenario=mismatch"]))
    assert plan.evaluation is not None and plan.evaluation.dynamics is not None
    assert plan.evaluation.dynamics.name == "realistic"
    assert load_plan(composer("train")).evaluation.dynamics is None  # robust: the model


def test_the_deployed_policy_corrects_its_rpms_exactly_as_in_training(composer, vehicle: Vehicle) -> None:
    """With ``action.observers`` the training env and the deployed policy apply the same
    motor correction and target shift, step for step, under a perturbed vehicle (weaker,
    heavier, lagging motors, a steady force); and the correction is not a no-op there."""
    ranges = load_dynamics(
        composer(
            "train",
            [
                "dynamics.thrust_scale=0.9",
                "dynamics.mass_scale=1.2",
                "dynamics.motor_tau_up_s=0.06",
                "dynamics.motor_tau_down_s=0.09",
                "dynamics.external_force_N=0.02",
            ],
        ).dynamics,
        "dynamics",
    )
    task = TaskSettings(
        observation=ObservationSettings(kind="heading", clip_position=0.3),
        action=ActionSettings(observers=ObserverSettings(horizontal_stiffness=8.0)),
        episode_s=2.0,
    )
    rng = np.random.default_rng(5)
    dims = [task.observation.dim, 32, 4]
    weights = [rng.normal(0, 0.5, (dims[i + 1], dims[i])) for i in range(2)]
    biases = [rng.normal(0, 0.1, dims[i + 1]) for i in range(2)]
    policy = LearnedPolicy(weights, biases, header_for(task, vehicle, "tanh", True, SimSettings().dt))
    reloaded_header = header_from(json.loads(json.dumps(asdict(policy.header))), "test")
    assert reloaded_header == policy.header  # the vehicle and observer settings survive the file
    env = QuadVecEnv(8, vehicle, SimSettings(), task, NEAR, seed=3, dynamics=ranges)
    obs = env.reset()
    starts = env.task.states.copy()
    trained, uncorrected = [], []
    for _ in range(40):
        actions = policy.actions(obs)
        uncorrected.append(vehicle.hover_rpm * (1 + task.action.scale * actions))
        step = env.task.step(actions)
        trained.append(step.rpm)
        obs = step.obs
    mismatch = draw_mismatch(ranges, 8, 0, 240, load_vehicle())
    flights = fly(
        make_simulator(vehicle, SimSettings(), 8), policy, starts, np.tile([0.0, 0.0, 1.0, 0.0], (8, 1)), 40, mismatch=mismatch
    )
    np.testing.assert_allclose(flights.rpms[:, :40].transpose(1, 0, 2), np.array(trained), rtol=1e-9)
    assert np.mean(np.array(trained)[-10:] / np.array(uncorrected)[-10:]) > 1.03  # making up ~10 % of thrust, 20 % of weight


def test_a_cleared_drone_starts_its_estimates_afresh(vehicle: Vehicle) -> None:
    correction = MotorCorrection(vehicle, ObserverSettings(), 1 / 30)
    states = np.zeros((3, 12))
    states[:, 2] = 1.0
    rpm = np.full((3, 4), vehicle.hover_rpm)
    for _ in range(5):
        states[:, 8] -= 0.05  # sinking: less lift than commanded
        correction.observe(states)
        corrected = correction(states, rpm)
    assert np.all(corrected > rpm)
    correction.clear(np.array([1]))
    states[:, 8] -= 0.05
    correction.observe(states)
    after = correction(states, rpm)
    np.testing.assert_array_equal(after[1], rpm[1])  # no estimate, and no residual from before the clear
    assert np.all(after[[0, 2]] > corrected[[0, 2]])
