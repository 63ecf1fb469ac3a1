"""From a composed Hydra config to the validated objects the simulator and task take."""

from __future__ import annotations

from typing import Any

from quadcurr.configtools import build
from quadcurr.sim.base import SimSettings
from quadcurr.task.domains import InitDomain
from quadcurr.task.settings import TaskSettings
from quadcurr.vehicle import Vehicle


def load_environment(cfg: Any) -> tuple[Vehicle, SimSettings, TaskSettings]:
    """The ``vehicle``, ``sim`` and ``task`` groups of ``cfg``, validated."""
    return (
        build(Vehicle, cfg.get("vehicle"), "vehicle"),
        build(SimSettings, cfg.get("sim"), "sim"),
        build(TaskSettings, cfg.get("task"), "task"),
    )


def load_domain(values: Any, key: str) -> InitDomain:
    return build(InitDomain, values, key)
