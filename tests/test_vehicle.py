"""The identified Crazyflie 2.1 (``vehicle=cf21``): its thrust curve, its asymmetric motors, both
backends flying them alike, and the vehicle settings that cannot fly refused by name."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from domains import OMEGA3

from quadcurr.config import load_environment
from quadcurr.errors import ConfigError
from quadcurr.sim import SimSettings, make_simulator
from quadcurr.sim.agreement import backend_agreement
from quadcurr.vehicle import ThrustCurve, Vehicle, load_vehicle

NO_DAMPING = SimSettings(damping=0.0, ground=False)


@pytest.fixture
def cf21() -> Vehicle:
    return load_vehicle("cf21")


def test_cf21_is_the_identified_crazyflie(cf21: Vehicle) -> None:
    """drone-models' cf2x_L250: 31.9 g, thrust 2.458e-10 rpm² − 5.382e-7 rpm, 0.12 N at most,
    yaw torque 0.00735 m per N; hand-solved hover 18 967.8 RPM."""
    assert cf21.hover_rpm == pytest.approx(18967.77, abs=0.05)
    assert float(cf21.thrust.thrust(cf21.hover_rpm)) == pytest.approx(0.0319 * 9.81 / 4, rel=1e-12)
    assert cf21.max_thrust == pytest.approx(0.12, rel=1e-5)
    assert cf21.thrust_to_weight == pytest.approx(1.534, abs=1e-3)
    assert cf21.motor_tau_up_s == 0.136 and cf21.motor_tau_down_s == 0.108
    assert cf21.torque_to_thrust / 0.0251 < 0.3  # 3–4× less yaw authority than cf2x


def test_the_thrust_curve_inverts_on_its_rising_side(cf21: Vehicle) -> None:
    curve = cf21.thrust
    rpm = np.linspace(curve.rising_from, cf21.max_rpm, 200)
    np.testing.assert_allclose(curve.rpm(curve.thrust(rpm)), rpm, rtol=1e-9, atol=1e-6)
    assert curve.rising_from == pytest.approx(5.382196214637237e-7 / 2.4582929831265485e-10)  # the root
    assert np.all(curve.thrust(np.array([0.0, 100.0, 1500.0])) == 0.0)  # never negative below it
    assert float(curve.rpm(-1.0)) == curve.rising_from  # no thrust asked: the least speed on the rising side
    quadratic = ThrustCurve(3.16e-10, 0.0, 0.0)
    assert float(quadratic.rpm(quadratic.thrust(14000.0))) == pytest.approx(14000.0, rel=1e-15)


def test_both_backends_fly_the_curve_and_the_asymmetric_motors_alike(cf21: Vehicle) -> None:
    """Doublets raise and lower motors, so both time constants act; agreement to rounding."""
    report = backend_agreement(cf21, SimSettings(), horizon_s=1.0, seed=0, random_start=OMEGA3)
    assert report["max_position_error_m"] < 1e-9
    assert report["max_attitude_error_deg"] < 1e-4


@pytest.mark.parametrize(
    "wrong",
    [
        {"thrust": ThrustCurve(2.4582929831265485e-10, 0.0, 0.0)},  # the linear term dropped
        {"motor_tau_up_s": 0.108, "motor_tau_down_s": 0.136},  # rise and fall swapped
        {"torque_to_thrust": 0.0251},  # cf2x's yaw authority
    ],
)
def test_the_agreement_check_notices_a_wrong_model(cf21: Vehicle, wrong: dict) -> None:
    report = backend_agreement(cf21, SimSettings(), horizon_s=1.0, seed=0, vector_vehicle=dataclasses.replace(cf21, **wrong))
    assert report["max_position_error_m"] > 1e-4 or report["max_attitude_error_deg"] > 0.05


@pytest.mark.parametrize("backend", ["vector", "pybullet"])
def test_the_motors_rise_and_fall_with_their_own_time_constants(cf21: Vehicle, backend: str) -> None:
    """From hover, a step up and a step down of 10 %: after one control step the motors have
    closed 1 − exp(−Δt/τ) of the gap, with the rise constant up and the fall constant down."""
    settings = dataclasses.replace(NO_DAMPING, backend=backend)
    for factor, tau in ((1.1, cf21.motor_tau_up_s), (0.9, cf21.motor_tau_down_s)):
        sim = make_simulator(cf21, settings, 1)
        start = np.zeros((1, 12))
        start[0, 2] = 1.0
        sim.reset(start)
        command = factor * cf21.hover_rpm
        sim.step(np.full((1, 4), command))
        expected = command - (command - cf21.hover_rpm) * np.exp(-settings.dt / tau)
        np.testing.assert_allclose(sim.motor_speeds(), expected, rtol=1e-12)
        sim.close()


@pytest.mark.parametrize(
    ("override", "key", "says"),
    [
        ("vehicle.max_rpm=15000", "vehicle.thrust", "carry"),  # the curve cannot lift the weight within its range
        ("vehicle.thrust.linear=-5e-6", "vehicle.thrust", "carry"),
        ("vehicle.thrust.quadratic=0", "vehicle.thrust.quadratic", "positive"),
        ("vehicle.motor_tau_down_s=-0.1", "vehicle.motor_tau_down_s", "non-negative"),
        ("vehicle.motor_tau_up_s=-0.01", "vehicle.motor_tau_up_s", "non-negative"),
        ("vehicle.torque_to_thrust=0", "vehicle.torque_to_thrust", "positive"),
        ("vehicle.torque_to_thrust=-0.005", "vehicle.torque_to_thrust", "positive"),
        ("sim.control_hz=100", "sim.control_hz", "multiple"),  # 240 Hz physics: 100 Hz does not divide it
    ],
)
def test_a_vehicle_that_cannot_fly_is_refused_by_name(composer, override: str, key: str, says: str) -> None:
    with pytest.raises(ConfigError) as info:
        load_environment(composer("train", ["vehicle=cf21", override]))
    assert info.value.key == key and says in str(info.value)
