"""Crazyflie simulators: PyBullet (the reference) and a batched numba model (for training)."""

from __future__ import annotations

from quadcurr.sim.base import STATE_DIM, SimSettings, Simulator
from quadcurr.vehicle import Vehicle


def make_simulator(vehicle: Vehicle, settings: SimSettings, n: int) -> Simulator:
    """The backend that ``settings.backend`` names, holding ``n`` drones."""
    if n < 1:
        raise ValueError(f"need at least one drone, got n={n}")
    if settings.backend == "vector":
        from quadcurr.sim.vector import VectorSimulator

        return VectorSimulator(vehicle, settings, n)
    from quadcurr.sim.pybullet_sim import PyBulletSimulator

    return PyBulletSimulator(vehicle, settings, n)


__all__ = ["STATE_DIM", "SimSettings", "Simulator", "make_simulator"]
