"""The success rule: K full accepting cycles made by the path's own moves, then the dwell.

A cycle is complete once every accepting set F_j has been visited since the previous cycle;
the start's label never counts. These tests script paths on one-row maps (1 px = 1 m, every
step exactly D = 1 m) for a recurrence mission and for ``F G home`` (an ε-jump).
"""

from __future__ import annotations

import numpy as np
from env_automata import FullSteps, fga_ldba
from learn_fixtures import make_map

from ltlsynth.automata.translate import translate
from ltlsynth.env.config import EnvConfig
from ltlsynth.env.maps import LabelledMap, StartSpec
from ltlsynth.env.product import ProductEnv, Step
from ltlsynth.logic.parser import parse

RIGHT, LEFT = np.array([[0.0, 1.0]]), np.array([[0.0, -1.0]])


def row_map(labels: list[int], props: tuple[str, ...], start_col: int) -> LabelledMap:
    """A one-row map, 1 px = 1 m, D = 1 m, starting in the middle of column ``start_col``."""
    start = StartSpec("point", point=(start_col + 0.5, 0.5))
    arr = np.array([labels], dtype=np.int16)
    return make_map(arr, props, width=float(len(labels)), step=1.0, max_steps=200, start=start)


def drive(env: ProductEnv, moves: list[np.ndarray | int]) -> list[Step]:
    """Apply moves (a heading, or an ε-choice k ≥ 1) and return every step."""
    out = []
    for m in moves:
        if isinstance(m, int):
            out.append(env.step(RIGHT, np.array([m])))
        else:
            out.append(env.step(m))
    return out


def surveillance_env(config: EnvConfig | None = None) -> ProductEnv:
    """``G F goal1 & G F goal2 & G !unsafe`` on [goal1, -, -, goal2, unsafe], start at col 1."""
    props = ("goal1", "goal2", "unsafe")
    ldba = translate(parse("G F goal1 & G F goal2 & G !unsafe"), exclusive=props).ldba
    env = ProductEnv(ldba, row_map([1, 0, 0, 2, 3], props, 1), num_envs=1, config=config)
    env.rover.rng = FullSteps()  # type: ignore[assignment]
    env.reset()
    return env


def test_touching_one_target_of_a_patrol_is_no_cycle_and_no_success() -> None:
    env = surveillance_env()
    steps = drive(env, [LEFT] + [RIGHT, LEFT] * 40)  # goal1 again and again
    assert [int(s.info["cycles"][0]) for s in steps] == [0] * len(steps)
    assert not any(bool(s.success[0]) for s in steps)


def test_a_patrol_succeeds_after_three_full_cycles_and_the_dwell() -> None:
    env = surveillance_env()
    # goal1 (col 0) then goal2 (col 3): q1 ∈ F1 waits for goal2, q0 ∈ F2 waits for goal1
    steps = drive(env, [LEFT] + [RIGHT] * 3 + [LEFT] * 3 + [RIGHT] * 3)
    cycles = [int(s.info["cycles"][0]) for s in steps]
    assert cycles == [0, 0, 0, 1, 1, 1, 2, 2, 2, 3]
    assert [bool(s.info["cycle"][0]) for s in steps].count(True) == 3
    assert not any(bool(s.success[0]) for s in steps)
    dwell = EnvConfig().success_dwell
    hold = drive(env, [LEFT, RIGHT] * dwell)  # keep patrolling, never on unsafe
    success = [bool(s.success[0]) for s in hold]
    assert success == [False] * (dwell - 1) + [True] * (len(hold) - dwell + 1)


def test_the_number_of_cycles_is_a_setting() -> None:
    env = surveillance_env(EnvConfig(success_cycles=1, success_dwell=0))
    steps = drive(env, [LEFT, RIGHT, RIGHT, RIGHT])
    assert [bool(s.success[0]) for s in steps] == [False, False, False, True]


def test_a_start_on_a_target_does_not_count_as_a_visit() -> None:
    props = ("goal", "unsafe")
    ldba = translate(parse("G F goal & G !unsafe"), exclusive=props).ldba
    env = ProductEnv(ldba, row_map([1, 1, 0, 2], props, 0), num_envs=1)
    env.rover.rng = FullSteps()  # type: ignore[assignment]
    env.reset()  # on goal: the automaton reads it, but no cycle is made
    assert int(env.cycles[0]) == 0
    steps = drive(env, [RIGHT, RIGHT, LEFT])  # goal again by a move, off it, back on it
    assert [int(s.info["cycles"][0]) for s in steps] == [1, 1, 2]


def test_stay_at_home_counts_cycles_from_the_jump_on() -> None:
    ldba = fga_ldba()  # 0 waits, ε-jump to 1 (G a, accepting), ¬a → sink 2
    env = ProductEnv(ldba, row_map([0, 1, 1], ("a",), 0), num_envs=1)
    env.rover.rng = FullSteps()  # type: ignore[assignment]
    env.reset()
    steps = drive(env, [RIGHT, 1])  # onto a, then the ε-jump
    assert [int(s.q[0]) for s in steps] == [0, 1]
    assert int(steps[-1].info["cycles"][0]) == 1  # the jump's state is the first visit
    k = EnvConfig().success_cycles
    dwell = EnvConfig().success_dwell
    stay = drive(env, [RIGHT, LEFT] * (dwell + k))  # between the two a pixels
    cycles = [int(s.info["cycles"][0]) for s in stay]
    assert cycles[: k + 1] == list(range(2, k + 3))
    success = [bool(s.success[0]) for s in stay]
    first = success.index(True)
    assert first == (k - 1) + dwell - 1 and all(success[first:])


def test_jumping_away_from_home_falls_into_the_sink_and_never_succeeds() -> None:
    env = ProductEnv(fga_ldba(), row_map([0, 1, 1], ("a",), 0), num_envs=1)
    env.rover.rng = FullSteps()  # type: ignore[assignment]
    env.reset()
    steps = drive(env, [1, RIGHT, LEFT])  # jump off home, step onto a, back off it
    assert bool(steps[-1].terminated[0]) and not any(bool(s.success[0]) for s in steps)
