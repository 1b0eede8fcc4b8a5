"""The ceiling's dynamic programme (``ltlsynth.env.bound``) on hand-made maps whose optimal
success is known in closed form, a recurrence mission, an ε-edge mission, and agreement of the
DP policy's rollouts in the real environment with the computed probabilities."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from env_automata import fga_ldba, gfa_gfb_ldba
from learn_fixtures import make_map

from ltlsynth.automata.translate import translate
from ltlsynth.env.bound import bound_grid, solve, start_map, start_values
from ltlsynth.env.config import EnvConfig
from ltlsynth.env.kernel import rover_kernel
from ltlsynth.env.maps import StartSpec
from ltlsynth.env.table_policy import TablePolicy
from ltlsynth.learn.evaluate import rollout
from ltlsynth.logic.parser import parse

REACH = "F g & G !u"


def reach_avoid(labels: np.ndarray, *, step: float, start: StartSpec | None = None):
    """``F g & G !u`` (g = class 1, u = class 2) on ``labels``, 1 px = 1 m."""
    props = ("g", "u")
    ldba = translate(parse(REACH), exclusive=props).ldba
    cols = labels.shape[1]
    lmap = make_map(
        labels.astype(np.int16), props, width=float(cols), step=step, max_steps=400, start=start
    )
    return ldba, lmap


def test_the_kernel_integrates_the_step_length_over_the_cell() -> None:
    # due east with D = 2 cells from a uniform point of the cell: x + d lands 0, 1, 2 cells on
    # with probabilities 1/4, 1/2, 1/4
    k = rover_kernel(1.0, 1.0, 2.0, headings=4)
    east = {o: w for o, w in zip(zip(k.dr[0], k.dc[0], strict=True), k.w[0], strict=True) if w}
    assert east.keys() == {(0, 0), (0, 1), (0, 2)}
    assert east[0, 0] == pytest.approx(0.25)
    assert east[0, 1] == pytest.approx(0.5)
    assert np.allclose(k.w.sum(axis=1), 1.0)


def test_a_corridor_with_one_heading_overshoots_with_the_known_probability() -> None:
    # [u, start, g, u] in one row, D = 2 m, headings E/S/W/N: east reaches g w.p. 1/2, overshoots
    # into u w.p. 1/4 and stays w.p. 1/4, so the ceiling is 1/2 / (1 - 1/4) = 2/3
    ldba, lmap = reach_avoid(np.array([[2, 0, 1, 2]]), step=2.0)
    b = solve(bound_grid(ldba, lmap, headings=4))
    assert b.converged
    q = start_values(b.value, 1, ldba, lmap, np.array([[1.5, 0.5]]))
    assert q[0] == pytest.approx(2 / 3, abs=2e-3)


def test_with_many_headings_the_rover_creeps_up_and_never_overshoots() -> None:
    ldba, lmap = reach_avoid(np.array([[2, 0, 1, 2]]), step=2.0)
    b = solve(bound_grid(ldba, lmap, headings=32))
    assert start_values(b.value, 1, ldba, lmap, np.array([[1.5, 0.5]]))[0] > 0.999


def walled_labels() -> np.ndarray:
    """A 24 × 24 m field, the goal (5 × 5 m) inside a closed u ring 3 m thick."""
    labels = np.zeros((24, 24), np.int64)
    labels[11:22, 11:22] = 2
    labels[14:19, 14:19] = 1
    return labels


def test_a_target_behind_a_wall_has_ceiling_zero_and_a_start_on_a_sink_label_too() -> None:
    ldba, lmap = reach_avoid(walled_labels(), step=1.5)
    b = solve(bound_grid(ldba, lmap))
    outside = start_values(b.value, 1, ldba, lmap, np.array([[3.5, 3.5], [20.0, 4.0]]))
    assert outside.tolist() == [0.0, 0.0]
    assert start_values(b.value, 1, ldba, lmap, np.array([[16.5, 16.5]]))[0] == 1.0  # on g
    assert start_values(b.value, 1, ldba, lmap, np.array([[12.5, 12.5]]))[0] == 0.0  # on u
    assert np.isnan(start_map(b.value, 1, ldba, lmap)[12, 12])


def open_labels() -> np.ndarray:
    """A 20 × 20 m field with a (class 1) and b (class 2), 5 × 5 m each, far apart."""
    labels = np.zeros((20, 20), np.int64)
    labels[2:7, 2:7] = 1
    labels[13:18, 13:18] = 2
    return labels


def test_a_recurrence_mission_on_open_ground_is_won_from_everywhere() -> None:
    ldba = gfa_gfb_ldba()
    lmap = make_map(open_labels().astype(np.int16), ("a", "b"), width=20.0, step=1.5)
    g = bound_grid(ldba, lmap)
    b = solve(g)
    assert b.winning.all()  # no sink: every cell, every state can visit a and b forever
    assert np.all(b.value == 1.0)
    # the in-region policy heads for the set the state is not in: from state 1 (saw a) to b
    row, col = 10, 10
    heading = g.kernel.headings[b.heading[1, row, col]]  # (sin, cos)
    assert heading[0] > 0 and heading[1] > 0  # towards b, south-east


def test_a_recurrence_mission_with_one_target_walled_off_has_ceiling_zero() -> None:
    props = ("a", "b", "u")
    ldba = translate(parse("G F a & G F b & G !u"), exclusive=props).ldba
    labels = walled_labels() + 1  # the ring is u (class 3), b (class 2) inside it
    labels[labels == 1] = 0
    labels[2:5, 2:5] = 1
    lmap = make_map(labels.astype(np.int16), props, width=24.0, step=1.5)
    b = solve(bound_grid(ldba, lmap))
    assert float(np.nanmax(start_map(b.value, 1, ldba, lmap))) == 0.0


def test_f_g_a_jumps_on_a_and_stays() -> None:
    ldba = fga_ldba()
    labels = np.zeros((20, 20), np.int64)
    labels[5:15, 5:15] = 1
    lmap = make_map(labels.astype(np.int16), ("a",), width=20.0, step=1.5)
    b = solve(bound_grid(ldba, lmap))
    assert np.all(b.value[0] > 0.999)  # walk onto a, jump, stay: from anywhere
    assert b.epsilon[0, 10, 10] == 1  # in a's middle the jump is taken
    assert b.epsilon[0, 0, 0] == 0  # far off a the rover moves first
    assert b.winning[1, 8:12, 8:12].all() and not b.winning[1, 0, 0]


def test_the_dp_policy_in_the_real_environment_scores_its_ceiling(tmp_path: Path) -> None:
    # [u, start, g, u] with headings E/S/W/N: the DP's table (due east), rolled out in ProductEnv
    # (continuous positions, the env's success rule) from uniform starts in the start pixel.
    # Its true success is ∫ f with f(x) = 1/2 + 1/2 ∫_x^2 f, f = e^{(2-x)/2} / 2: e^{1/2} - 1
    # = 64.9 %; the cell model, which forgets where in the pixel a short step left the rover,
    # computes 2/3 (docs/bound.md: the discretisation gap)
    ldba, lmap = reach_avoid(np.array([[2, 0, 1, 2]]), step=2.0)
    config = EnvConfig(max_steps=200)
    g = bound_grid(ldba, lmap, config, headings=4)
    b = solve(g)
    policy = TablePolicy(g.kernel.headings, b.heading, b.epsilon, 1, (4.0, 1.0), (1, 4))
    (tmp_path / "policy.npz").write_bytes(policy.to_bytes())  # the run folder's format
    policy = TablePolicy.load(tmp_path / "policy.npz")
    rng = np.random.default_rng(0)
    n = 20_000
    starts = np.stack([rng.uniform(1, 2, n), rng.uniform(0, 1, n)], axis=1)
    ceiling = start_values(b.value, 1, ldba, lmap, starts).mean()
    res = rollout(policy, ldba, lmap, starts, env_config=config, seed=1)  # type: ignore[arg-type]
    success = float((res.outcome == 0).mean())
    sigma = np.sqrt(ceiling * (1 - ceiling) / n)
    assert ceiling == pytest.approx(2 / 3, abs=2e-3)
    assert abs(success - (np.exp(0.5) - 1)) < 3 * sigma
    assert abs(success - ceiling) < 3 * sigma + 0.02
