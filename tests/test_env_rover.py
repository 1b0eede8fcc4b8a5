"""Rover dynamics: step length in (0, D], heading respected, boundary clamp, seeds, batching."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ltlsynth.env.rover import Rover, move, normalise_headings

W, H, D = 100.0, 60.0, 2.0


def test_step_length_within_0_D_and_heading_respected() -> None:
    rover = Rover(W, H, D, seed=1)
    n = 4096
    theta = np.random.default_rng(2).uniform(0, 2 * np.pi, n)
    action = np.stack([np.sin(theta), np.cos(theta)], 1) * 3.7  # any length: normalised
    pos = np.tile([50.0, 30.0], (n, 1))
    new = rover.step(pos, action)
    delta = new - pos
    dist = np.hypot(delta[:, 0], delta[:, 1])
    assert (dist > 0).all() and (dist <= D + 1e-12).all()
    assert dist.max() > 0.99 * D and dist.min() < 0.01 * D  # uniform over (0, D]
    np.testing.assert_allclose(np.arctan2(delta[:, 1], delta[:, 0]) % (2 * np.pi), theta, atol=1e-9)


def test_heading_convention_is_sin_cos_from_x_towards_y() -> None:
    rover = Rover(W, H, D, seed=0)
    pos = np.array([[50.0, 30.0]] * 4)
    action = np.array([[0.0, 1.0], [1.0, 0.0], [0.0, -1.0], [-1.0, 0.0]])  # (sin, cos)
    d = rover.step(pos, action) - pos
    assert d[0, 0] > 0 and d[0, 1] == 0  # θ = 0: +x
    assert d[1, 1] > 0 and d[1, 0] == 0  # θ = π/2: +y (down the image rows)
    assert d[2, 0] < 0 and d[3, 1] < 0


def test_boundary_clamps_onto_the_edge() -> None:
    pos = np.array([[99.5, 30.0], [0.2, 0.1], [10.0, 59.9]])
    heading = normalise_headings(np.array([[0.0, 1.0], [-1.0, -1.0], [1.0, 0.0]]))
    new = move(pos, heading, np.full(3, 2.0), W, H)
    assert new.tolist() == [[100.0, 30.0], [0.0, 0.0], [10.0, 60.0]]


@pytest.mark.parametrize("bad", [[0.0, 0.0], [np.nan, 1.0], [np.inf, 0.0]])
def test_zero_or_nonfinite_heading_is_a_clear_error(bad: list[float]) -> None:
    with pytest.raises(ValueError, match="nonzero finite"):
        normalise_headings(np.array([[1.0, 0.0], bad]))


def test_same_seed_same_moves_and_reseed_restarts() -> None:
    a = np.random.default_rng(5).standard_normal((64, 2))
    pos = np.full((64, 2), 20.0)
    r1, r2 = Rover(W, H, D, disturbance=0.3, seed=9), Rover(W, H, D, disturbance=0.3, seed=9)
    p1, p2 = r1.step(pos, a), r2.step(pos, a)
    assert np.array_equal(p1, p2)
    r1.reseed(9)
    assert np.array_equal(r1.step(pos, a), p2)
    assert not np.array_equal(
        Rover(W, H, D, seed=10).step(pos, a), Rover(W, H, D, seed=9).step(pos, a)
    )


def test_disturbance_is_bounded() -> None:
    rover = Rover(W, H, D, disturbance=0.5, seed=3)
    pos = np.full((2000, 2), 30.0)
    action = np.tile([0.0, 1.0], (2000, 1))
    d = rover.step(pos, action) - pos
    assert (np.hypot(d[:, 0], d[:, 1]) <= D * 1.5 + 1e-9).all()
    assert np.abs(d[:, 1]).max() > 0  # the push leaves the heading's line


@settings(max_examples=40, deadline=None)
@given(st.integers(1, 40), st.integers(0, 2**32 - 1))
def test_batched_equals_looped_single_rovers(n: int, seed: int) -> None:
    rng = np.random.default_rng(seed)
    pos = rng.uniform([0, 0], [W, H], (n, 2))
    heading = normalise_headings(rng.standard_normal((n, 2)) + 1e-3)
    dist = D * (1 - rng.random(n))
    push = rng.uniform(-1, 1, (n, 2))
    batched = move(pos, heading, dist, W, H, push)
    for i in range(n):
        one = move(pos[i : i + 1], heading[i : i + 1], dist[i : i + 1], W, H, push[i : i + 1])
        assert np.array_equal(one[0], batched[i])
    # the generator's stream is the same whether drawn at once or one by one
    r_batch, r_loop = Rover(W, H, D, seed=seed), Rover(W, H, D, seed=seed)
    looped = np.concatenate([r_loop.draw_distances(1) for _ in range(n)])
    assert np.array_equal(r_batch.draw_distances(n), looped)
