"""Shared fixtures: the default vehicle and settings, a Hydra composer for ``conf/``, and
synthetic policies that exercise every branch an exported controller has."""

from __future__ import annotations

import dataclasses
import itertools
from collections.abc import Callable, Iterator

import numpy as np
import pytest
from hydra import compose, initialize_config_module
from omegaconf import DictConfig

from quadcurr.controllers.learned import LearnedPolicy
from quadcurr.controllers.loading import load_policy
from quadcurr.sim import SimSettings
from quadcurr.task.observation import ObservationSettings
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


def _synthetic_policy(
    kind: str,
    memory: bool,
    activation: str = "tanh",
    bounded_mean: bool = True,
    seed: int = 0,
    action_history: int = 1,
    rate_history: int = 0,
    attitude_filter_tau: float | None = None,
    attitude_filter_rates: bool = False,
) -> LearnedPolicy:
    """Random weights behind the shipped header, changed to exercise every branch the export
    has: both observation kinds, integral (with a limit small enough to saturate), previous
    actions (one or a history), observed rates of the last steps, disturbance observer and attitude filter (low-pass or complementary), both activations, bounded or clipped
    means. Weights are large enough that actions reach their limits."""
    shipped = load_policy("paper")
    observation = ObservationSettings(
        kind=kind,
        clip_position=0.3,
        position_scale=2.0,
        integral_gain=2.0 if memory else 0.0,
        integral_limit=0.01,
        integral_zone=0.2,
        action_history=action_history if memory else 0,
        rate_history=rate_history,
        disturbance_tau=0.2 if memory else None,
        attitude_filter_tau=attitude_filter_tau,
        attitude_filter_rates=attitude_filter_rates,
    )
    header = dataclasses.replace(
        shipped.header,
        observation=observation,
        activation=activation,
        bounded_mean=bounded_mean,
        control_dt=1 / 30,
        gravity=9.8 if memory else None,
    )
    rng = np.random.default_rng(seed)
    sizes = [observation.dim, 32, 32, 4]
    weights = [rng.normal(0, 1.5 / np.sqrt(a), (b, a)) for a, b in itertools.pairwise(sizes)]
    biases = [rng.normal(0, 0.3, b) for b in sizes[1:]]
    return LearnedPolicy(weights, biases, header)


@pytest.fixture
def synthetic_policy() -> Callable[..., LearnedPolicy]:
    """``synthetic_policy(kind, memory, activation="tanh", bounded_mean=True, seed=0)``."""
    return _synthetic_policy
