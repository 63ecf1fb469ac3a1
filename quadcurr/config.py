"""From a composed Hydra config to the validated objects the simulator and task take."""

from __future__ import annotations

from typing import Any

from quadcurr.configtools import build
from quadcurr.sim.base import SimSettings
from quadcurr.task.domains import InitDomain
from quadcurr.task.settings import TaskSettings
from quadcurr.vehicle import Vehicle, load_vehicle

DEFAULT_VEHICLE = "cf21"  # the Crazyflie that exists: what a controller flies unless told otherwise
UNNAMED_VEHICLE = "cf2x"  # what every policy file that does not name its vehicle was trained on


def load_environment(cfg: Any) -> tuple[Vehicle, SimSettings, TaskSettings]:
    """The ``vehicle``, ``sim`` and ``task`` groups of ``cfg``, validated."""
    return (
        build(Vehicle, cfg.get("vehicle"), "vehicle"),
        build(SimSettings, cfg.get("sim"), "sim"),
        build(TaskSettings, cfg.get("task"), "task"),
    )


def load_domain(values: Any, key: str) -> InitDomain:
    return build(InitDomain, values, key)


def resolve_vehicle(values: Any, trained_on: Vehicle | None, has_policy: bool) -> Vehicle:
    """The vehicle a command flies or exports: ``vehicle=`` when given (``values``), else the
    one the policy was trained on (``trained_on``; a policy file that names none was trained
    on cf2x), else (no policy: a PID) the default Crazyflie."""
    if values is not None:
        return build(Vehicle, values, "vehicle")
    if trained_on is not None:
        return trained_on
    return load_vehicle(UNNAMED_VEHICLE if has_policy else DEFAULT_VEHICLE)
