"""The reference controller: its equilibrium and model are the simulators', and it flies."""

from __future__ import annotations

import numpy as np
import pytest
from domains import REGION_A

from quadcurr.configtools import build
from quadcurr.controllers.reference import (
    ReferenceController,
    ReferenceWeights,
    control_period_model,
    equilibrium,
    physics_step_model,
)
from quadcurr.errors import ConfigError
from quadcurr.evaluation.metrics import trial_metrics
from quadcurr.evaluation.rollout import draw_mismatch, fly
from quadcurr.sim import SimSettings, make_simulator
from quadcurr.sim.perturbation import Perturbation
from quadcurr.task.dynamics import load_dynamics
from quadcurr.vehicle import load_vehicle

CF21 = load_vehicle("cf21")
SETTINGS = SimSettings(backend="vector")


def realistic_dynamics():
    from importlib.resources import files

    import yaml

    return load_dynamics(yaml.safe_load((files("quadcurr.conf") / "dynamics" / "realistic.yaml").read_text()), "dynamics")


def realistic(n: int, seed: int) -> Perturbation:
    return draw_mismatch(realistic_dynamics(), n, seed, SETTINGS.physics_hz, CF21).perturbation


def test_the_equilibrium_carries_the_weight_with_no_torque() -> None:
    truth = realistic(8, seed=1)
    for i in range(len(truth)):
        rpm, _ = equilibrium(CF21, truth, i)
        curve = CF21.thrust.thrust(rpm)
        thrust = truth.thrust_scale[i] * curve
        xy = CF21.motor_xy
        weight = CF21.mass * truth.mass_scale[i] * CF21.gravity
        assert np.sum(thrust) == pytest.approx(np.linalg.norm([0, 0, weight] - truth.external_force_N[i]))
        assert xy[:, 1] @ thrust == pytest.approx(0.0, abs=1e-12)
        assert xy[:, 0] @ thrust == pytest.approx(0.0, abs=1e-12)
        yaw = CF21.motor_spin @ (CF21.torque_to_thrust * truth.torque_scale[i] * curve)
        assert yaw == pytest.approx(0.0, abs=1e-12)


def test_the_control_period_model_predicts_the_simulator_near_hover() -> None:
    """A small deviation flown one control period by the vector simulator lands where the
    linear model says, latency, motor lag, inertia and yaw torque drawn from the spread. The
    motors start at hover, so the equilibrium is kept near it (no weight or thrust offset) and
    the lag alike both ways, as the model has it."""
    truth = realistic(1, seed=4)
    near_hover = {
        "mass_scale": np.ones(1),
        "thrust_scale": np.ones((1, 4)),
        "external_force_N": np.zeros((1, 3)),
        "motor_tau_up_s": np.array([0.1]),
        "motor_tau_down_s": np.array([0.1]),
        "latency_steps": np.array([5]),
    }
    truth = Perturbation(**{**vars(truth), **near_hover})
    rpm, _ = equilibrium(CF21, truth, 0)
    a, b = physics_step_model(CF21, truth, 0, rpm, SETTINGS)
    f, g, queued = control_period_model(a, b, SETTINGS.substeps, 5)
    assert queued == 1
    sim = make_simulator(CF21, SETTINGS, 1)
    sim.set_perturbation(truth)
    start = np.zeros(12)
    start[[0, 2, 3, 7, 9]] = [0.01, 1.0, 0.005, 0.02, 0.05]
    sim.reset(start[None])
    command = rpm + np.array([30.0, -20.0, 10.0, 25.0])
    sim.step(command[None])
    state = sim.states()[0]
    hover = np.full(4, CF21.hover_rpm)
    z = np.concatenate([start - np.r_[0, 0, 1.0, np.zeros(9)], hover - rpm, hover - rpm])
    predicted = f @ z + g @ (command - rpm)
    assert np.allclose(predicted[:12], state - np.r_[0, 0, 1.0, np.zeros(9)], rtol=1e-2, atol=3e-4)


def test_the_reference_meets_the_spec_on_the_model_and_the_realistic_spread() -> None:
    n = 60
    starts = REGION_A.sample(np.random.default_rng(0), n)
    targets = np.tile([0.0, 0.0, 1.0, 0.0], (n, 1))
    controller = ReferenceController(CF21, ReferenceWeights(), SETTINGS)
    model = fly(make_simulator(CF21, SETTINGS, n), controller, starts, targets, 300)
    assert trial_metrics(model.t, model.states, model.targets)["success"].mean() >= 0.95
    mismatch = draw_mismatch(realistic_dynamics(), n, 0, SETTINGS.physics_hz, CF21)
    spread = fly(make_simulator(CF21, SETTINGS, n), controller, starts, targets, 300, mismatch=mismatch)
    assert trial_metrics(spread.t, spread.states, spread.targets)["success"].mean() >= 0.9


def test_an_lqr_designed_for_the_latency_holds_it_where_one_designed_without_flips(composer) -> None:
    """Not told the truth, the LQR flies the model's design point: at 20 ms of latency the
    design without latency loses its attitude loop, one designed for 15 ms holds it."""
    n = 60
    starts = REGION_A.sample(np.random.default_rng(1), n)
    targets = np.tile([0.0, 0.0, 1.0, 0.0], (n, 1))
    latency_20ms = load_dynamics(composer("evaluate", ["dynamics=latency_20ms"]).dynamics, "dynamics")
    late = draw_mismatch(latency_20ms, n, 0, SETTINGS.physics_hz, CF21)
    success = {}
    for latency in (0.0, 0.015):
        weights = ReferenceWeights(integral_m_s=0.05, integral_zone_m=0.3, assumed_latency_s=latency)
        controller = ReferenceController(CF21, weights, SETTINGS, told_truth=False)
        flight = fly(make_simulator(CF21, SETTINGS, n), controller, starts, targets, 300, mismatch=late)
        success[latency] = trial_metrics(flight.t, flight.states, flight.targets)["success"].mean()
    assert success[0.0] < 0.5 and success[0.015] >= 0.8, success


@pytest.mark.parametrize("name", ["assumed_latency_s", "assumed_motor_tau_up_s"])
def test_a_negative_design_point_is_rejected(name: str) -> None:
    with pytest.raises(ConfigError, match=f"controller.{name}"):
        build(ReferenceWeights, {name: -0.01}, "controller")


@pytest.mark.parametrize("name", ["position_m", "integral_m_s", "yaw_clip_deg"])
def test_bad_reference_weights_are_rejected(name: str) -> None:
    with pytest.raises(ConfigError, match=f"controller.{name}"):
        build(ReferenceWeights, {name: 0.0}, "controller")


def test_the_frontier_flies_every_point_and_skips_a_policy_off_its_rate(composer, synthetic_policy, tmp_path) -> None:
    from quadcurr import load_policy
    from quadcurr.evaluation.frontier import frontier_figure, frontier_points, measure

    policy = synthetic_policy(load_policy("paper").header.observation.kind, memory=False)  # trained, says its header, at 30 Hz
    policy.save(tmp_path / "policy.npz")
    overrides = [
        "scenario.trials=6",
        "spreads=[0.0,1.0]",
        "control_hz=[30,60]",
        "progress=false",
        f"policy={tmp_path / 'policy.npz'}",
    ]
    cfg = composer("frontier", overrides)
    points = frontier_points(cfg)
    assert {(p.set_name, p.spread) for p in points} == {("realistic", 0.0), ("realistic", 1.0), ("stress", 1.0)}
    table = measure(cfg, report=lambda line: None)
    learned = table[table["controller"] == "ppo"]
    assert not learned.empty and set(learned["control_hz"]) <= {30}  # the shipped policy's own rate only
    assert set(table[table["controller"] == "reference"]["control_hz"]) == {30, 60}
    reference = table[(table["controller"] == "reference") & (table["spread"] == 0.0)]
    assert (reference["success_rate"] == 1.0).all()
    frontier_figure(table, tmp_path / "frontier.png")
    assert (tmp_path / "frontier.png").stat().st_size > 0


def test_the_frontier_rejects_spreads_outside_zero_to_one(composer) -> None:
    from quadcurr.evaluation.frontier import frontier_points

    with pytest.raises(ConfigError, match="spreads"):
        frontier_points(composer("frontier", ["spreads=[0.0,1.5]"]))


def test_the_lqr_keeps_to_the_model_when_told_the_truth() -> None:
    truth = realistic(3, seed=2)
    told = ReferenceController(CF21, ReferenceWeights(), SETTINGS)
    blind = ReferenceController(CF21, ReferenceWeights(), SETTINGS, told_truth=False)
    for controller in (told, blind):
        controller.know(truth)
        controller.reset(3)
    assert blind.name == "lqr" and told.name == "reference"
    assert np.allclose([m.rpm for m in blind._models], CF21.hover_rpm)
    assert not np.allclose([m.rpm for m in told._models], CF21.hover_rpm)
