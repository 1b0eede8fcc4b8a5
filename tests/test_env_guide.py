"""The map's planner: D against an independent BFS and the Bellman fixed point; the guide's
headings and ε-choices, and a guided rollout that succeeds."""

from __future__ import annotations

import networkx as nx
import numpy as np
from env_automata import fga_ldba, gfa_gfb_ldba, melas_ldba
from hypothesis import given, settings
from hypothesis import strategies as st
from learn_fixtures import make_map, reach_avoid_labels, reach_avoid_ldba

from ltlsynth.env.config import EnvConfig
from ltlsynth.env.guide import Guide, acceptance_distance
from ltlsynth.env.maps import StartSpec
from ltlsynth.env.product import ProductEnv, build_tables


def _classes(props: tuple[str, ...]) -> list[frozenset[str]]:
    """The label classes of an exclusive legend binding these propositions."""
    return [frozenset(), *(frozenset((p,)) for p in props)]


def grid_bfs(labels: np.ndarray, goal: int, blocked: set[int]) -> np.ndarray:
    """Fewest 8-connected moves from every pixel onto a ``goal`` pixel, never onto ``blocked``."""
    rows, cols = labels.shape
    graph = nx.DiGraph()
    for r in range(rows):
        for c in range(cols):
            for dr in (-1, 0, 1):
                for dc in (-1, 0, 1):
                    r2, c2 = r + dr, c + dc
                    if 0 <= r2 < rows and 0 <= c2 < cols and labels[r2, c2] not in blocked:
                        graph.add_edge((r, c), (r2, c2) if labels[r2, c2] != goal else "goal")
    graph.add_nodes_from((r, c) for r in range(rows) for c in range(cols))
    dist = nx.single_source_shortest_path_length(graph.reverse(), "goal")
    out = np.full(labels.shape, np.inf)
    for node, d in dist.items():
        if node != "goal":
            out[node] = d
    return out


def bellman_distance(tables, labels: np.ndarray) -> np.ndarray:
    """The definition iterated to its fixed point over the whole grid (slow, obviously right):
    D(p, z) = 1 + min over p' in p's 3 × 3 block of (0 if the move pays else D(p', z'))."""
    t, lab = tables, labels.astype(np.int64)
    num_z = t.num_states * t.num_frontiers
    k = np.arange(num_z)[:, None, None] * t.num_symbols + lab[None]
    moved_to, paid, dead = t.next_z[k], t.in_frontier[k], t.sink_next[k]
    flat = np.arange(lab.size).reshape(lab.shape)
    d = np.full(moved_to.shape, np.inf)
    while True:
        enter = np.where(paid, 0.0, np.where(dead, np.inf, d.reshape(num_z, -1)[moved_to, flat]))
        pad = np.pad(enter, ((0, 0), (1, 1), (1, 1)), constant_values=np.inf)
        h, w = lab.shape
        best = np.min([pad[:, i : i + h, j : j + w] for i in range(3) for j in range(3)], axis=0)
        new = np.minimum(d, 1.0 + best)
        for e in range(t.num_symbols - t.num_classes):
            for z in range(num_z):
                z2 = t.next_z[z * t.num_symbols + t.num_classes + e]
                if z2 >= 0:  # a jump is free, and not itself the reward
                    new[z] = np.minimum(new[z], new[z2])
        new[t.sink_of_z] = np.inf
        if np.array_equal(new, d):
            return d
        d = new


@settings(max_examples=40, deadline=None)
@given(
    mission=st.sampled_from(["reach_avoid", "melas", "gfa_gfb", "fga"]),
    rows=st.integers(1, 7),
    cols=st.integers(1, 9),
    data=st.data(),
)
def test_the_search_agrees_with_the_bellman_fixed_point(mission, rows, cols, data):
    ldba, props = {
        "reach_avoid": (reach_avoid_ldba(), ("g", "u")),
        "melas": (melas_ldba(), ("t1", "t2", "u")),
        "gfa_gfb": (gfa_gfb_ldba(), ("a", "b")),
        "fga": (fga_ldba(), ("a",)),  # an ε-jump: D(q0) = D(q1) wherever that is less
    }[mission]
    cells = data.draw(
        st.lists(st.integers(0, len(props)), min_size=rows * cols, max_size=rows * cols)
    )
    labels = np.array(cells, np.int16).reshape(rows, cols)
    tables = build_tables(ldba, _classes(props))
    assert np.array_equal(acceptance_distance(tables, labels), bellman_distance(tables, labels))


def test_distance_is_the_shortest_path_round_the_wall_onto_the_goal():
    labels = reach_avoid_labels()  # 1 = g, 2 = u: a wall with a gap at the bottom
    d = acceptance_distance(build_tables(reach_avoid_ldba(), _classes(("g", "u"))), labels)
    assert np.array_equal(d[0], grid_bfs(labels, goal=1, blocked={2}))
    assert d[0, 0, 0] > abs(14 - 0) + 1  # the wall forces a detour (Chebyshev distance is 14)
    # the accepting loop pays every move that avoids u; the sink pays nothing ever
    assert np.all(d[1][labels != 2] == 1) and np.all(np.isinf(d[2]))


def test_melas_distance_goes_through_t1_then_t2_and_t2_is_blocked_before_t1():
    labels = np.zeros((5, 12), np.int16)
    labels[2, 10] = 1  # t1 in the east
    labels[2, 1] = 2  # t2 in the west
    labels[:, 5] = 3  # u: a full wall ...
    labels[4, 5] = 0  # ... with a gap in the bottom row
    d = acceptance_distance(build_tables(melas_ldba(), _classes(("t1", "t2", "u"))), labels)
    q0, q1, loop = d[0], d[1], d[2]  # the fixture's states: 0, 1, the t2 loop 2, the sink 3
    assert loop[2, 1] == 1  # on t2 in the accepting loop, staying there pays at once
    assert q1[2, 2] == 1 and q1[2, 0] == 1  # next to t2
    # from q0 at t2's neighbour: round the wall to t1, then all the way back onto t2
    assert q0[2, 2] == q1[2, 10] + grid_bfs(labels, 1, {2, 3})[2, 2]
    assert np.isinf(d[3]).all()  # the sink


def test_a_jump_is_not_the_reward_staying_after_it_is():
    labels = np.array([[0, 0, 0, 1, 1]], np.int16)  # F G a: home (a) at the east end
    d = acceptance_distance(build_tables(fga_ldba(), _classes(("a",))), labels)
    # q0 reaches a paid move by walking to a and jumping there: distance to a's pixels + 1
    assert d[0, 0].tolist() == [3.0, 2.0, 1.0, 1.0, 1.0]
    assert d[1, 0, 3:].tolist() == [1.0, 1.0] and np.isinf(d[1, 0, 0])


def reach_avoid_env(num_envs: int = 64) -> tuple[ProductEnv, Guide]:
    lmap = make_map(reach_avoid_labels(), ("g", "u"), start=StartSpec("random-safe"))
    env = ProductEnv(reach_avoid_ldba(), lmap, num_envs=num_envs, seed=0)
    return env, Guide(env.tables, lmap)


def test_the_guide_heads_round_the_wall_not_into_it():
    env, guide = reach_avoid_env(1)
    env.reset(starts=np.array([[8.0, 3.0]]))  # west of the wall (columns 9-10, rows 0-12)
    heading, eps = guide.act(env.positions, env.product_state, np.random.default_rng(0))
    dx, dy = heading[0, 1], heading[0, 0]  # (sin, cos) → the move is (cos, sin)
    assert dy > 0.5 and abs(dx) < 0.9  # south, towards the gap at the bottom
    assert eps.tolist() == [0]


def test_guided_rovers_reach_the_goal():
    env, guide = reach_avoid_env()
    env.reset(seed=0)
    rng, done = np.random.default_rng(0), np.zeros(env.num_envs, bool)
    won = np.zeros(env.num_envs, bool)
    for _ in range(env.max_steps):
        heading, eps = guide.act(env.positions, env.product_state, rng)
        st = env.step(heading, eps)
        won |= st.success & ~done
        done |= st.success | st.terminated | st.truncated
    assert won.mean() > 0.9


def test_the_guide_jumps_where_staying_pays():
    lmap = make_map(np.array([[0] * 12 + [1] * 8] * 20, np.int16), ("a",), width=20.0, step=1.0)
    env = ProductEnv(fga_ldba(), lmap, num_envs=2, config=EnvConfig(max_steps=60))
    guide = Guide(env.tables, lmap)
    env.reset(starts=np.array([[2.5, 10.5], [17.5, 10.5]]))  # off a; in the middle of a
    _, eps = guide.act(env.positions, env.product_state, np.random.default_rng(0))
    assert eps.tolist() == [0, 1]


def test_the_guide_steps_into_a_target_thinner_than_a_step_not_along_its_edge():
    labels = np.zeros((20, 40), np.int16)
    labels[:, 20:22] = 1  # g: a streak 2 m wide, a step covers up to 8 m
    lmap = make_map(labels, ("g", "u"), width=40.0, step=8.0)
    env = ProductEnv(reach_avoid_ldba(), lmap, num_envs=1, seed=0)
    guide = Guide(env.tables, lmap)
    env.reset(starts=np.array([[19.9, 10.0]]))  # just west of the streak
    rng, paid = np.random.default_rng(0), 0
    for _ in range(10):
        heading, eps = guide.act(env.positions, env.product_state, rng)
        paid += int(env.step(heading, eps).reward[0] > 0)
    assert paid > 0
