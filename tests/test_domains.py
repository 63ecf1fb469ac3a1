"""Initialization domains: every sample inside its region, and the region covered."""

from __future__ import annotations

import numpy as np
import pytest

from quadcurr.task.domains import InitDomain, PositionRegion

N = 20000


@pytest.mark.parametrize(
    "region",
    [
        PositionRegion("cylinder", (0.0, 0.0, 1.0), radius=2.0, height=2.0),  # Ω2, Ω3, C
        PositionRegion("cylinder", (0.0, 0.0, 1.0), radius=1.5, height=1.5),  # A
        PositionRegion("annulus", (0.0, 0.0, 1.0), radius=2.0, inner_radius=1.5, height=2.0),  # B
    ],
)
def test_positions_lie_in_and_cover_the_region(region: PositionRegion) -> None:
    pos = region.sample(np.random.default_rng(0), N)
    assert region.contains(pos).all()
    offset = pos - np.asarray(region.center)
    r = np.hypot(offset[:, 0], offset[:, 1])
    assert r.min() < region.inner_radius + 0.02 and r.max() > region.radius - 0.01
    # uniform in area: the fraction inside the mid-area radius is one half
    mid = np.sqrt(0.5 * (region.inner_radius**2 + region.radius**2))
    assert np.mean(r < mid) == pytest.approx(0.5, abs=0.02)
    assert offset[:, 2].min() < -0.49 * region.height and offset[:, 2].max() > 0.49 * region.height
    angle = np.arctan2(offset[:, 1], offset[:, 0])
    counts, _ = np.histogram(angle, bins=8, range=(-np.pi, np.pi))
    assert counts.min() > 0.8 * N / 8


def test_point_region_is_the_point() -> None:
    region = PositionRegion("point", (0.0, 0.0, 0.0))
    np.testing.assert_array_equal(region.sample(np.random.default_rng(0), 5), np.zeros((5, 3)))


def test_attitude_and_velocity_ranges() -> None:
    domain = InitDomain(
        position=PositionRegion("point", (0.0, 0.0, 1.0)),
        roll_deg=(-15, 15),
        pitch_deg=(-15, 15),
        yaw_deg=(-180, 180),
        linear_velocity=(-1, 1),
        angular_velocity=(-1, 1),
    )
    states = domain.sample(np.random.default_rng(1), N)
    for col, bound in ((3, np.radians(15)), (4, np.radians(15)), (5, np.pi)):
        assert np.abs(states[:, col]).max() <= bound
        assert np.abs(states[:, col]).max() > 0.98 * bound
    assert np.abs(states[:, 6:12]).max() <= 1.0
    assert (np.abs(states[:, 6:12]).max(axis=0) > 0.99).all()
    assert np.abs(states[:, 6:12].mean(axis=0)).max() < 0.03


def test_zero_width_ranges_are_fixed_values() -> None:
    states = InitDomain().sample(np.random.default_rng(2), 10)
    np.testing.assert_array_equal(states[:, 3:], 0.0)
    np.testing.assert_array_equal(states[:, :3], np.tile([0.0, 0.0, 1.0], (10, 1)))
