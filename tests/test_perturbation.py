"""Model mismatch in both backends: the same perturbation gives the same flight, and each
effect (mass, thrust, torque, motor lag at the physics rate, latency, force) is the physics."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from quadcurr.sim import SimSettings, make_simulator
from quadcurr.sim.agreement import backend_agreement
from quadcurr.sim.perturbation import Perturbation
from quadcurr.task.domains import InitDomain, PositionRegion
from quadcurr.vehicle import Vehicle, load_vehicle

EVERYTHING = Perturbation(
    mass_scale=np.array([1.2]),
    inertia_scale=np.array([[0.8, 1.1, 1.2]]),
    thrust_scale=np.array([[0.9, 1.05, 1.1, 0.95]]),
    torque_scale=np.array([[0.5, 1.5, 1.0, 2.0]]),
    motor_tau_up_s=np.array([0.05]),
    motor_tau_down_s=np.array([0.12]),
    latency_steps=np.array([7]),
    external_force_N=np.array([[0.02, -0.03, 0.01]]),
)
IN_THE_AIR = InitDomain(
    position=PositionRegion("cylinder", (0.0, 0.0, 1.5), radius=1.0, height=0.5),
    roll_deg=(-15, 15),
    pitch_deg=(-15, 15),
    yaw_deg=(-180, 180),
    linear_velocity=(-1, 1),
    angular_velocity=(-1, 1),
)
NO_DAMPING = SimSettings(damping=0.0)


def test_backends_agree_to_machine_precision_under_every_perturbation(vehicle: Vehicle) -> None:
    report = backend_agreement(vehicle, SimSettings(), horizon_s=1.0, seed=0, random_start=IN_THE_AIR, perturbation=EVERYTHING)
    assert report["max_position_error_m"] < 1e-12
    assert report["max_attitude_error_deg"] < 1e-4  # arccos of a dot product ≈ 1: its noise floor


def expected_climb_rate(vehicle: Vehicle, p: Perturbation, command: float, lag_at_control_rate: bool = False) -> float:
    """Vertical speed after one control step from hover at rest, level, no damping: each
    physics step the motors receive the command of ``latency`` steps ago (hover before), move
    a fraction 1 − exp(−dt/τ) towards it, and their thrust acts for the step. With
    ``lag_at_control_rate`` (the mistake to catch) the motors move once, by the fraction of a
    whole control period, and hold that speed for the step."""
    dt = 1.0 / NO_DAMPING.physics_hz
    hover = vehicle.hover_rpm
    speed, vz = hover, 0.0
    mass = vehicle.mass * p.mass_scale[0]
    for k in range(NO_DAMPING.substeps):
        received = hover if k < p.latency_steps[0] else command
        tau = p.motor_tau_up_s[0] if received > speed else p.motor_tau_down_s[0]
        if lag_at_control_rate:
            if k == 0:
                speed = speed + (1 - np.exp(-NO_DAMPING.dt / tau)) * (command - speed)
        else:
            speed = received if tau == 0 else speed + (1 - np.exp(-dt / tau)) * (received - speed)
        thrust = float(vehicle.thrust.thrust(speed)) * p.thrust_scale[0].sum()
        vz += dt * ((thrust + p.external_force_N[0, 2]) / mass - vehicle.gravity)
    return vz


def climb(vehicle: Vehicle, backend: str, p: Perturbation, command: float) -> tuple[float, float]:
    sim = make_simulator(vehicle, dataclasses.replace(NO_DAMPING, backend=backend), 1)
    sim.set_perturbation(p)
    start = np.zeros((1, 12))
    start[0, 2] = 1.0
    sim.reset(start)
    sim.step(np.full((1, 4), command))
    vz, speed = sim.states()[0, 8], sim.motor_speeds()[0, 0]
    sim.close()
    return vz, speed


@pytest.mark.parametrize("backend", ["vector", "pybullet"])
def test_motor_lag_runs_at_the_physics_rate_and_latency_to_the_step(vehicle: Vehicle, backend: str) -> None:
    lagged = dataclasses.replace(
        Perturbation.nominal(1, load_vehicle()),
        mass_scale=np.array([1.1]),
        thrust_scale=np.array([[1.1, 0.95, 1.1, 0.95]]),  # no roll or pitch torque: it stays level
        motor_tau_up_s=np.array([0.04]),
        motor_tau_down_s=np.array([0.1]),
        latency_steps=np.array([3]),
        external_force_N=np.array([[0.0, 0.0, -0.01]]),
    )
    command = 1.15 * vehicle.hover_rpm
    expected = expected_climb_rate(vehicle, lagged, command)
    vz, speed = climb(vehicle, backend, lagged, command)
    assert vz == pytest.approx(expected, rel=1e-9, abs=1e-12)
    # the motor closed the gap for the 5 steps after the latency, at the rise time constant
    dt = 1.0 / NO_DAMPING.physics_hz
    assert speed == pytest.approx(command - (command - vehicle.hover_rpm) * np.exp(-5 * dt / 0.04), rel=1e-12)
    # the check can tell: a lag applied once per control step, or a latency one step off, differ
    no_latency = dataclasses.replace(lagged, latency_steps=np.array([0]))
    assert (
        abs(
            expected_climb_rate(vehicle, no_latency, command, lag_at_control_rate=True)
            - climb(vehicle, backend, no_latency, command)[0]
        )
        > 1e-4
    )
    for off_by_one in (2, 4):
        wrong = expected_climb_rate(vehicle, dataclasses.replace(lagged, latency_steps=np.array([off_by_one])), command)
        assert abs(wrong - vz) > 1e-4


def test_the_yaw_torque_of_each_motor_scales_alone(vehicle: Vehicle) -> None:
    """Hovering level at rest: only the torque coefficients differ, so only yaw accelerates,
    by (km/kf)·Σ spin·scale·thrust(rpm) / (Izz·scale)."""
    p = dataclasses.replace(
        Perturbation.nominal(1, load_vehicle()),
        torque_scale=np.array([[0.5, 1.5, 1.0, 2.0]]),
        inertia_scale=np.array([[1.0, 1.0, 1.3]]),
    )
    for backend in ("vector", "pybullet"):
        sim = make_simulator(vehicle, dataclasses.replace(NO_DAMPING, backend=backend), 1)
        sim.set_perturbation(p)
        start = np.zeros((1, 12))
        start[0, 2] = 1.0
        sim.reset(start)
        sim.step(np.full((1, 4), vehicle.hover_rpm))
        torque = vehicle.torque_to_thrust * vehicle.weight_per_motor * float(vehicle.motor_spin @ p.torque_scale[0])
        expected = torque / (vehicle.inertia[2] * 1.3) / NO_DAMPING.control_hz
        state = sim.states()[0]
        sim.close()
        assert state[11] == pytest.approx(expected, rel=1e-9)
        assert np.abs(state[9:11]).max() < 1e-12 and abs(state[8]) < 1e-9


def test_the_nominal_perturbation_changes_nothing(vehicle: Vehicle, backend: str) -> None:
    rng = np.random.default_rng(3)
    commands = vehicle.hover_rpm * (1 + 0.05 * rng.uniform(-1, 1, (20, 2, 4)))
    runs = []
    for perturb in (False, True):
        sim = make_simulator(vehicle, SimSettings(backend=backend), 2)
        if perturb:
            sim.set_perturbation(EVERYTHING.subset(np.array([0, 0])))
            sim.set_perturbation(Perturbation.nominal(2, load_vehicle()))
        sim.reset(IN_THE_AIR.sample(np.random.default_rng(0), 2))
        for c in commands:
            sim.step(c)
        runs.append(sim.states())
        sim.close()
    np.testing.assert_array_equal(runs[0], runs[1])


def test_bad_perturbations_are_refused() -> None:
    with pytest.raises(ValueError, match="thrust_scale"):
        dataclasses.replace(Perturbation.nominal(1, load_vehicle()), thrust_scale=np.zeros((1, 4)))
    with pytest.raises(ValueError, match="non-negative"):
        dataclasses.replace(Perturbation.nominal(1, load_vehicle()), motor_tau_up_s=np.array([-0.1]))
    with pytest.raises(ValueError, match="shape"):
        dataclasses.replace(Perturbation.nominal(2, load_vehicle()), mass_scale=np.ones(3))
