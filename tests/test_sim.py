"""The simulator backends: hover, control authority signs, ground, and agreement."""

from __future__ import annotations

import contextlib
import dataclasses
from pathlib import Path

import numpy as np
import pybullet as p
import pytest
from domains import OMEGA3

from quadcurr.sim import SimSettings, make_simulator
from quadcurr.sim.agreement import backend_agreement
from quadcurr.sim.rotations import euler_rates, euler_to_matrix, euler_to_quat, quat_to_euler
from quadcurr.vehicle import Motor, Vehicle


def fly(vehicle: Vehicle, settings: SimSettings, start: np.ndarray, rpm: np.ndarray, steps: int) -> np.ndarray:
    sim = make_simulator(vehicle, settings, 1)
    sim.reset(start[None])
    for _ in range(steps):
        sim.step(rpm[None])
    return sim.states()[0]


def test_hover_rpm_matches_spec(vehicle: Vehicle) -> None:
    assert vehicle.hover_rpm == pytest.approx(14468.4, abs=0.1)
    assert vehicle.max_rpm == pytest.approx(21702.6, abs=0.1)


def test_hover_rpm_holds_the_drone_still(vehicle: Vehicle, sim_settings: SimSettings) -> None:
    start = np.zeros(12)
    start[2] = 1.0
    end = fly(vehicle, sim_settings, start, np.full(4, vehicle.hover_rpm), steps=60)  # 2 s
    np.testing.assert_allclose(end[:3], [0.0, 0.0, 1.0], atol=1e-6)
    np.testing.assert_allclose(end[3:], 0.0, atol=1e-6)


def test_drone_on_the_ground_rests_without_sliding(vehicle: Vehicle, sim_settings: SimSettings) -> None:
    """Ω1 starts at z = 0: the body must rest on the plane, not get pushed out of it."""
    below_hover = np.full(4, 0.9 * vehicle.hover_rpm)
    end = fly(vehicle, sim_settings, np.zeros(12), below_hover, steps=30)
    np.testing.assert_allclose(end[:3], 0.0, atol=2e-3)
    assert np.degrees(np.abs(end[3:6])).max() < 0.5


@pytest.mark.parametrize(
    ("raised", "axis", "why"),
    [
        ((2, 3), 3, "left motors (y > 0) up: positive roll"),
        ((1, 2), 4, "back motors (x < 0) up: positive pitch, nose down"),
        ((1, 3), 5, "motors with positive reaction torque up: positive yaw"),
    ],
)
def test_asymmetric_rpm_turns_the_right_way(
    vehicle: Vehicle, sim_settings: SimSettings, raised: tuple[int, int], axis: int, why: str
) -> None:
    start = np.zeros(12)
    start[2] = 1.0
    rpm = np.full(4, vehicle.hover_rpm)
    rpm[list(raised)] *= 1.01
    rpm[[i for i in range(4) if i not in raised]] *= 0.99
    end = fly(vehicle, sim_settings, start, rpm, steps=6)
    assert end[axis] > np.radians(1.0), why
    others = [a for a in (3, 4, 5) if a != axis]
    assert np.abs(end[others]).max() < 0.1 * end[axis], why


def test_positive_pitch_accelerates_forward(vehicle: Vehicle, sim_settings: SimSettings) -> None:
    start = np.zeros(12)
    start[2] = 1.0
    start[4] = np.radians(10.0)
    end = fly(vehicle, sim_settings, start, np.full(4, vehicle.hover_rpm * 1.02), steps=10)
    assert end[6] > 0.1 and abs(end[7]) < 1e-6


def test_euler_conventions_match_pybullet() -> None:
    rng = np.random.default_rng(3)
    euler = rng.uniform([-1.4, -1.4, -3.1], [1.4, 1.4, 3.1], (50, 3))
    ours = euler_to_quat(euler)
    for e, q in zip(euler, ours):
        theirs = np.array(p.getQuaternionFromEuler(e.tolist()))
        assert min(np.abs(q - theirs).max(), np.abs(q + theirs).max()) < 1e-12
        np.testing.assert_allclose(p.getEulerFromQuaternion(q.tolist()), e, atol=1e-9)
    np.testing.assert_allclose(quat_to_euler(ours), euler, atol=1e-9)


def test_euler_rates_turn_the_attitude_by_the_world_angular_velocity() -> None:
    """Moving the Euler angles at ``euler_rates`` turns the rotation as dR/dt = [ω]× R."""
    rng = np.random.default_rng(4)
    euler = rng.uniform([-1.2, -1.2, -3.1], [1.2, 1.2, 3.1], (50, 3))
    omega = rng.uniform(-5, 5, (50, 3))
    h = 1e-6
    rates = euler_rates(euler, omega)
    turning = (euler_to_matrix(euler + h * rates) - euler_to_matrix(euler - h * rates)) / (2 * h)
    wx, wy, wz = omega[:, 0], omega[:, 1], omega[:, 2]
    zero = np.zeros(50)
    skew = np.stack([np.stack([zero, -wz, wy], -1), np.stack([wz, zero, -wx], -1), np.stack([-wy, wx, zero], -1)], -2)
    np.testing.assert_allclose(turning, skew @ euler_to_matrix(euler), atol=1e-6)


def test_backends_agree_over_one_second(vehicle: Vehicle) -> None:
    report = backend_agreement(vehicle, SimSettings(), horizon_s=1.0, seed=0, random_start=OMEGA3)
    assert report["horizon_s"] == pytest.approx(1.0)
    assert set(report["scenarios"]) == {"hover", "roll_doublet", "pitch_doublet", "yaw_doublet", "random"}
    assert report["max_position_error_m"] < 0.01
    assert report["max_attitude_error_deg"] < 1.0


def test_agreement_check_catches_a_flipped_spin(vehicle: Vehicle) -> None:
    flipped = list(vehicle.motors)
    flipped[0], flipped[1] = Motor(flipped[0].x, flipped[0].y, 1), Motor(flipped[1].x, flipped[1].y, -1)
    wrong = dataclasses.replace(vehicle, motors=tuple(flipped))
    report = backend_agreement(vehicle, SimSettings(), horizon_s=1.0, seed=0, vector_vehicle=wrong)
    assert report["scenarios"]["yaw_doublet"]["max_attitude_error_deg"] > 1.0


def test_agreement_check_catches_missing_damping(vehicle: Vehicle) -> None:
    """Without PyBullet's damping the vector model drifts (docs/specification.md §1)."""
    settings = SimSettings()
    undamped = dataclasses.replace(settings, damping=0.0)
    from quadcurr.sim.agreement import replay

    start = OMEGA3.sample(np.random.default_rng(1), 1)[0]
    rpm = np.full((30, 4), vehicle.hover_rpm)
    ref = replay(vehicle, dataclasses.replace(settings, backend="pybullet"), start, rpm)
    vec = replay(vehicle, undamped, start, rpm)
    assert np.linalg.norm(ref[-1, :3] - vec[-1, :3]) > 0.005


def test_vector_backend_steps_many_drones_independently(vehicle: Vehicle) -> None:
    settings = SimSettings(backend="vector")
    starts = OMEGA3.sample(np.random.default_rng(0), 8)
    rpm = vehicle.hover_rpm * (1 + 0.03 * np.random.default_rng(1).uniform(-1, 1, (8, 4)))
    batch = make_simulator(vehicle, settings, 8)
    batch.reset(starts)
    for _ in range(10):
        batch.step(rpm)
    for i in (0, 5):
        np.testing.assert_allclose(batch.states()[i], fly(vehicle, settings, starts[i], rpm[i], 10), atol=1e-12)


def test_reset_rejects_nan_states(vehicle: Vehicle, sim_settings: SimSettings) -> None:
    sim = make_simulator(vehicle, sim_settings, 1)
    bad = np.zeros((1, 12))
    bad[0, 4] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        sim.reset(bad)


def test_pybullet_writes_its_urdf_privately_and_leaves_nothing(vehicle: Vehicle, tmp_path: Path, monkeypatch) -> None:
    """A URDF at a guessable shared path could be planted by another user: it goes into a
    fresh 0700 directory that is gone once the bodies are loaded."""
    import stat
    import tempfile

    from quadcurr.sim import pybullet_sim

    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    seen: list[tuple[int, bool]] = []
    original = pybullet_sim.private_urdf

    @contextlib.contextmanager
    def watched(v):  # type: ignore[no-untyped-def]
        with original(v) as path:
            seen.append((stat.S_IMODE(path.parent.stat().st_mode), path.exists()))
            yield path

    monkeypatch.setattr(pybullet_sim, "private_urdf", watched)
    sim = make_simulator(vehicle, SimSettings(backend="pybullet"), 2)
    sim.step(np.full((2, 4), vehicle.hover_rpm))
    sim.close()
    assert seen == [(0o700, True)]
    assert list(tmp_path.iterdir()) == []
