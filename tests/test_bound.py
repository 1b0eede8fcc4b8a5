"""The ceiling's dynamic programme (``ltlsynth.env.bound``) on hand-made maps whose optimal
success is known in closed form, a recurrence mission, an ε-edge mission, and agreement of the
DP policy's rollouts in the real environment with the computed probabilities."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest
from env_automata import fga_ldba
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


def strip(max_steps: int, *, walled: bool):
    """``F G a & G !u`` on a 5 × 30 m field whose middle row (1 m) is a, between u rows when
    ``walled`` (else plain ground), D = 1 m, a disturbance of 0.2 D."""
    props = ("a", "u")
    labels = np.full((5, 30), 2 if walled else 0, np.int64)
    labels[2] = 1
    ldba = translate(parse("F G a & G !u"), exclusive=props).ldba
    lmap = make_map(labels.astype(np.int16), props, width=30.0, step=1.0, max_steps=max_steps)
    return ldba, lmap, EnvConfig(disturbance=0.2, max_steps=max_steps)


def stay_chance(kernel) -> float:
    """p: the best heading's chance of keeping a rover in its row (the strip's)."""
    keep = [w[dr == 0].sum() for w, dr in zip(kernel.w, kernel.dr, strict=True)]
    return float(max(keep))


@pytest.fixture(scope="module")
def walled_strip():
    """(LDBA, map, grid) of the strip between u rows (the kernel's quadrature takes seconds)."""
    ldba, lmap, config = strip(60, walled=True)
    return ldba, lmap, bound_grid(ldba, lmap, config)


@pytest.mark.parametrize("max_steps", [2, 3, 10, 23, 60])
def test_f_g_home_on_a_narrow_strip_under_a_disturbance_stays_with_the_known_chance(
    walled_strip, max_steps: int
) -> None:
    # a rover on the strip jumps (the first cycle), then each move must land on the strip: two
    # more cycles and the dwell of 20 make 22 moves, fewer when the step limit comes first (it
    # counts once the 3 cycles are made; waiting costs moves on the strip too). Along the strip
    # a move keeps its row with probability p = 1 - E|push_y| = 1 - 4r/(3π) from a uniform point
    # of the cell (r = βD = 0.2 cells), so the ceiling is p^(min(T, 23) - 1) for T ≥ 3, else 0.
    # The push can always carry the rover off the strip: the almost-sure (Büchi) region, the
    # old objective, is empty
    ldba, lmap, grid = walled_strip
    b = solve(dataclasses.replace(grid, horizon=max_steps))
    p = stay_chance(grid.kernel)
    assert p == pytest.approx(1 - 4 * 0.2 / (3 * np.pi), abs=2e-3)  # the kernel's quadrature
    want = p ** (min(max_steps, 23) - 1) if max_steps >= 3 else 0.0
    on_strip = start_values(b.value, 1, ldba, lmap, np.array([[0.5, 2.5], [15.2, 2.7]]))
    assert on_strip == pytest.approx([want, want], rel=1e-4, abs=1e-7)
    assert not b.safe.any()


def test_the_ceiling_counts_a_rover_that_times_its_cycles_to_the_step_limit() -> None:
    # on plain ground the rover may wander before it jumps: the env counts a path whose third
    # cycle falls on the last step, so the best policy reads the clock, waits near the strip and
    # jumps two moves before the limit, and beats staying 22 moves (docs/bound.md)
    ldba, lmap, config = strip(60, walled=False)
    g = bound_grid(ldba, lmap, config)
    b = solve(g)
    p = stay_chance(g.kernel)
    ceiling = start_values(b.value, 1, ldba, lmap, np.array([[15.5, 2.5]]))[0]
    assert p**22 < 0.2 < 0.6 < ceiling <= p**2


def corridor_ab(max_steps: int):
    """``G F a & G F b & G !u`` on a 1 × 80 m corridor, a = columns 0-3, b = 6-9, D = 2 m."""
    props = ("a", "b", "u")
    ldba = translate(parse("G F a & G F b & G !u"), exclusive=props).ldba
    labels = np.zeros((1, 80), np.int64)
    labels[0, 0:4], labels[0, 6:10] = 1, 2
    lmap = make_map(labels.astype(np.int16), props, width=80.0, step=2.0, max_steps=max_steps)
    return ldba, lmap


def corridor_reference(max_steps: int) -> np.ndarray:
    """The chance from each column of making the 3 cycles (a, b, a: the automaton waits for a
    first) within the limit: legs west to a (column ≤ 3), east to b (≥ 6), west to a, each move
    0, 1 or 2 columns on with probability 1/4, 1/2, 1/4 (the cell model of D = 2 m, clamped)."""
    cols = np.arange(80)
    legs = [(-1, cols <= 3), (1, cols >= 6), (-1, cols <= 3)]
    value = np.zeros((4, 80))
    value[3] = 1.0  # no sink on the corridor: three cycles made is a success
    for _ in range(max_steps):
        new = value.copy()
        for leg, (sign, target) in enumerate(legs):
            new[leg] = 0.0
            for step, w in ((0, 0.25), (1, 0.5), (2, 0.25)):
                to = np.clip(cols + sign * step, 0, 79)
                new[leg] += w * np.where(target[to], value[leg + 1, to], value[leg, to])
        value = new
    return value[0]


def test_a_recurrence_mission_makes_its_three_cycles_only_where_the_limit_allows() -> None:
    # from column s ≥ 12 the rover walks to a, b and a again: s + 4 columns at the least, at
    # most 2 a move, so with 30 moves no start beyond column 56 can make it (ceiling 0) while
    # the near ones make it almost surely (the old Büchi ceiling was 1 everywhere). Headings
    # E/S/W/N: the rover cannot shorten its steps to land on the near edge of a target
    ldba, lmap = corridor_ab(30)
    g = bound_grid(ldba, lmap, headings=4)
    b = solve(g)
    s = np.arange(12, 80)
    got = start_values(b.value, 1, ldba, lmap, np.stack([s + 0.5, np.full(s.size, 0.5)], 1))
    want = corridor_reference(30)[s]
    assert got == pytest.approx(want, abs=1e-4)
    assert np.all(got[s > 56] == 0.0) and np.all(got[s <= 14] > 0.99)
    assert 0.1 < got[s == 26][0] < 0.9
    west, east = g.kernel.headings[[b.heading[0, 0, 20], b.heading[1, 0, 2]], 1]  # cos θ
    assert west == -1.0 and east == 1.0  # q0 (waits for a) heads west, q1 on a east to b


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
    assert b.safe[1, 8:12, 8:12].all() and not b.safe[1, 0, 0]  # sure to stay on a forever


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


def test_the_dp_policy_stays_on_a_small_target_under_a_disturbance_as_often_as_computed() -> None:
    # F G a & G !u on a disc of radius 1.5 m (u around it), D = 1 m, a push of up to 1 m, cells
    # of 0.25 m: no heading is sure to stay (the Büchi value is 0), the rover must jump and then
    # land 22 times on the disc. The table's rollouts in ProductEnv (continuous positions, the
    # env's rule) from uniform starts near the centre score the computed chance within sampling
    # error plus the cell model's gap (docs/bound.md: 0.400 computed, 0.407 rolled out)
    props = ("a", "u")
    ldba = translate(parse("F G a & G !u"), exclusive=props).ldba
    yy, xx = (np.mgrid[0:32, 0:32] + 0.5) / 4
    labels = np.where((xx - 4) ** 2 + (yy - 4) ** 2 <= 1.5**2, 1, 2)
    lmap = make_map(labels.astype(np.int16), props, width=8.0, step=1.0, max_steps=40)
    config = EnvConfig(disturbance=1.0, max_steps=40)
    g = bound_grid(ldba, lmap, config)
    b = solve(g)
    assert not b.safe.any()
    policy = TablePolicy(g.kernel.headings, b.heading, b.epsilon, 1, (8.0, 8.0), (32, 32))
    rng = np.random.default_rng(0)
    n = 20_000
    starts = rng.uniform(3.5, 4.5, (n, 2))
    ceiling = start_values(b.value, 1, ldba, lmap, starts).mean()
    res = rollout(policy, ldba, lmap, starts, env_config=config, seed=1)  # type: ignore[arg-type]
    success = float((res.outcome == 0).mean())
    sigma = np.sqrt(ceiling * (1 - ceiling) / n)
    assert 0.3 < ceiling < 0.5
    assert abs(success - ceiling) < 3 * sigma + 0.02
