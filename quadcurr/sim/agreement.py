"""Cross-check of the two backends: the same starts and open-loop RPMs, side by side."""

from __future__ import annotations

from dataclasses import replace
from typing import Protocol

import numpy as np

from quadcurr.sim import SimSettings, make_simulator
from quadcurr.sim.perturbation import Perturbation
from quadcurr.sim.rotations import euler_to_quat
from quadcurr.vehicle import Vehicle


class StartSampler(Protocol):
    """Anything that draws start states, e.g. an initialization domain."""

    def sample(self, rng: np.random.Generator, n: int) -> np.ndarray:
        """(n, 12) start states."""


class AtRest:
    """Every start hovering at ``height`` above the origin, at rest."""

    def __init__(self, height: float = 1.0) -> None:
        self.height = height

    def sample(self, rng: np.random.Generator, n: int) -> np.ndarray:
        states = np.zeros((n, 12))
        states[:, 2] = self.height
        return states


def open_loop_scenarios(
    vehicle: Vehicle, steps: int, rng: np.random.Generator, random_start: StartSampler
) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """name -> (start state (12,), RPMs (steps, 4)): hover, roll/pitch/yaw doublets, random.

    A doublet raises one pair of motors and lowers the other by 2 % for a fifth of the
    horizon, then the reverse, then hovers; the pairs are chosen from the motor geometry, so
    the sign of the response is the vehicle's, not this function's.
    """
    hover = vehicle.hover_rpm
    at_target = np.zeros(12)
    at_target[2] = 1.0
    xy, spin = vehicle.motor_xy, vehicle.motor_spin
    pairs = {"roll_doublet": np.sign(xy[:, 1]), "pitch_doublet": -np.sign(xy[:, 0]), "yaw_doublet": spin}
    phase = max(1, steps // 5)
    scenarios = {"hover": (at_target, np.full((steps, 4), hover))}
    for name, sign in pairs.items():
        rpm = np.full((steps, 4), hover)
        rpm[:phase] *= 1.0 + 0.02 * sign
        rpm[phase : 2 * phase] *= 1.0 - 0.02 * sign
        scenarios[name] = (at_target, rpm)
    random_rpm = hover * (1.0 + 0.05 * rng.uniform(-1.0, 1.0, (steps, 4)))
    scenarios["random"] = (random_start.sample(rng, 1)[0], random_rpm)
    return scenarios


def replay(
    vehicle: Vehicle, settings: SimSettings, start: np.ndarray, rpm: np.ndarray, perturbation: Perturbation | None = None
) -> np.ndarray:
    """(steps + 1, 12) states of one drone flown open loop from ``start``."""
    sim = make_simulator(vehicle, settings, 1)
    if perturbation is not None:
        sim.set_perturbation(perturbation)
    sim.reset(start[None])
    out = [sim.states()[0]]
    for command in rpm:
        sim.step(command[None])
        out.append(sim.states()[0])
    sim.close()
    return np.array(out)


def attitude_error_deg(euler_a: np.ndarray, euler_b: np.ndarray) -> np.ndarray:
    """Rotation angle between two attitudes, in degrees (immune to Euler wrapping)."""
    dot = np.abs(np.sum(euler_to_quat(euler_a) * euler_to_quat(euler_b), axis=-1))
    return np.degrees(2.0 * np.arccos(np.clip(dot, 0.0, 1.0)))


def backend_agreement(
    vehicle: Vehicle,
    settings: SimSettings,
    horizon_s: float,
    seed: int = 0,
    random_start: StartSampler | None = None,
    vector_vehicle: Vehicle | None = None,
    perturbation: Perturbation | None = None,
) -> dict:
    """Largest position and attitude gaps between PyBullet and the vector model.

    ``random_start`` draws where the random-RPM flight starts (default: at rest at (0, 0, 1));
    ``perturbation`` (one drone's) applies to both; ``vector_vehicle`` lets a test give the
    vector model a deliberately wrong vehicle and check that the comparison notices.
    """
    steps = int(round(horizon_s * settings.control_hz))
    rng = np.random.default_rng(seed)
    scenarios = open_loop_scenarios(vehicle, steps, rng, random_start or AtRest())
    per_scenario = {}
    for name, (start, rpm) in scenarios.items():
        ref = replay(vehicle, replace(settings, backend="pybullet"), start, rpm, perturbation)
        vec = replay(vector_vehicle or vehicle, replace(settings, backend="vector"), start, rpm, perturbation)
        per_scenario[name] = {
            "max_position_error_m": float(np.max(np.linalg.norm(ref[:, :3] - vec[:, :3], axis=1))),
            "max_attitude_error_deg": float(np.max(attitude_error_deg(ref[:, 3:6], vec[:, 3:6]))),
        }
    return {
        "horizon_s": steps / settings.control_hz,
        "max_position_error_m": max(s["max_position_error_m"] for s in per_scenario.values()),
        "max_attitude_error_deg": max(s["max_attitude_error_deg"] for s in per_scenario.values()),
        "scenarios": per_scenario,
    }
