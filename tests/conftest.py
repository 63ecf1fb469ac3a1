"""Shared fixtures: the default vehicle and settings, and a Hydra composer for ``conf/``."""

from __future__ import annotations

from collections.abc import Iterator

import pytest
from hydra import compose, initialize_config_module
from omegaconf import DictConfig

from quadcurr.sim import SimSettings
from quadcurr.vehicle import Vehicle, load_vehicle


@pytest.fixture
def vehicle() -> Vehicle:
    return load_vehicle()


@pytest.fixture(params=["pybullet", "vector"])
def backend(request: pytest.FixtureRequest) -> str:
    return request.param


@pytest.fixture
def sim_settings(backend: str) -> SimSettings:
    return SimSettings(backend=backend)


@pytest.fixture
def composer() -> Iterator:
    """``composer(config_name, overrides)`` composes from the packaged configs."""

    def _compose(config_name: str, overrides: list[str] | None = None) -> DictConfig:
        return compose(config_name=config_name, overrides=overrides or [])

    with initialize_config_module(config_module="quadcurr.conf", version_base="1.3"):
        yield _compose
