"""The product environment: automaton runs, eq. 6 rewards, Def. 7 frontier, ε-choices, success."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest
from env_automata import (
    FullSteps,
    fga_ldba,
    gfa_gfb_ldba,
    melas_ldba,
    ref_acc,
    ref_in_frontier,
    ref_initial,
)
from hypothesis import given, settings
from hypothesis import strategies as st

from ltlsynth.automata.model.alphabet import Alphabet
from ltlsynth.automata.model.automaton import Automaton
from ltlsynth.automata.model.ldba import LDBA
from ltlsynth.automata.translate import translate
from ltlsynth.env.config import EnvConfig
from ltlsynth.env.maps import LabelledMap, MapWarning, StartSpec, load_map
from ltlsynth.env.product import ProductEnv, accepting_region
from ltlsynth.errors import ConfigError, MapError
from ltlsynth.logic.parser import parse, parse_file

MAPS = Path(__file__).parents[1] / "specs" / "maps"
KM = 1000.0


@pytest.fixture(scope="module")
def melas() -> LabelledMap:
    return load_map(MAPS / "melas.toml")


def grid_map(labels: list[list[int]], props: tuple[str, ...], **kw: object) -> LabelledMap:
    """A map straight from a label grid, 1 px = 1 m."""
    arr = np.array(labels, dtype=np.int16)
    fields: dict[str, object] = {
        "labels": arr,
        "propositions": props,
        "width_m": float(arr.shape[1]),
        "height_m": float(arr.shape[0]),
        "step_length_m": 1.0,
        "start": StartSpec("point", point=(0.5, 0.5)),
        "max_steps": 100,
        "image_path": Path("grid.png"),
        "legend_path": Path("grid.toml"),
    }
    fields.update(kw)
    return LabelledMap(**fields)  # type: ignore[arg-type]


RIGHT, LEFT = np.array([[0.0, 1.0]]), np.array([[0.0, -1.0]])


def oracle_replay(ldba: LDBA, labels: list[int], props: tuple[str, ...], r=(1.0, -1.0)):
    """Per step (q, reward, reset, 𝔸 mask, resets so far, cycles so far) of a label sequence
    (start label first).

    By Def. 6-7 and eq. 6; a reset is a step that visits every set still in a non-empty 𝔸; a
    cycle is complete when the moves since the last one (not the start) visited every set.
    """
    al = ldba.alphabet
    letter = [al.index(())] + [al.index((p,) if p in al.aps else ()) for p in props]

    def visited(q: int) -> frozenset[int]:
        return frozenset(j for j, f in enumerate(ldba.acceptance) if q in f)

    q = ldba.delta(ldba.initial, letter[labels[0]])
    front = ref_initial(ldba)
    resets = int(bool(front) and front <= visited(q))
    front = ref_acc(ldba, q, front)
    every = frozenset(range(len(ldba.acceptance)))
    seen: frozenset[int] = frozenset()
    out, cycles = [], 0
    for c in labels[1:]:
        q = ldba.delta(q, letter[c])
        reward = r[0] if ref_in_frontier(ldba, q, front) else r[1] if q in ldba.sinks else 0.0
        reset = bool(front) and front <= visited(q)
        resets += reset
        front = ref_acc(ldba, q, front)
        seen |= visited(q)
        if every and seen == every:
            cycles, seen = cycles + 1, frozenset()
        out.append((q, reward, reset, sum(1 << j for j in front), resets, cycles))
    return out


# ------------------------------------------------------------------ Def. 7 on G F a & G F b
def test_frontier_rule_on_gfa_gfb_step_by_step() -> None:
    lmap = grid_map([[0, 1, 2, 0]], ("a", "b"))  # none | a | b | none, 1 m each
    env = ProductEnv(gfa_gfb_ldba(), lmap, num_envs=1, seed=0)
    env.rover.rng = FullSteps()  # type: ignore[assignment]
    obs, q = env.reset()
    assert q.tolist() == [0] and env.frontier.tolist() == [0b11] and env.obs_dim == 4
    assert obs[0, 2:].tolist() == [1.0, 1.0]
    script = [  # move, expected (label, q, reward, reset, resets, frontier mask)
        (RIGHT, (1, 1, 1.0, False, 0, 0b10)),  # a ∈ F1: drop F1
        (RIGHT, (2, 2, 1.0, True, 1, 0b01)),  # b ∈ F2 = the last set: reset to all minus F2
        (RIGHT, (0, 0, 0.0, False, 1, 0b01)),
        (LEFT, (2, 2, 0.0, False, 1, 0b01)),  # F2 again: not in the frontier, no reward
        (LEFT, (1, 1, 1.0, True, 2, 0b10)),  # F1, the last set: reset to {F2}
        (LEFT, (0, 0, 0.0, False, 2, 0b10)),
        (RIGHT, (1, 1, 0.0, False, 2, 0b10)),
        (RIGHT, (2, 2, 1.0, True, 3, 0b01)),
    ]
    for i, (move, (label, q2, reward, reset, resets, mask)) in enumerate(script):
        s = env.step(move)
        got = (
            int(s.info["label"][0]),
            int(s.q[0]),
            float(s.reward[0]),
            bool(s.info["reset"][0]),
            int(s.info["resets"][0]),
            int(s.info["frontier"][0]),
        )
        assert got == (label, q2, reward, reset, resets, mask), f"step {i}"
        assert s.obs[0, 2:].tolist() == [float(mask & 1), float(mask >> 1 & 1)]
        assert not s.terminated[0] and not s.truncated[0]


def translated_gfa_gfb() -> LDBA:
    """The translator's ``G F a & G F b`` over exclusive {a, b} (two accepting sets)."""
    return translate(parse("G F a & G F b"), exclusive="all").ldba


@pytest.mark.parametrize("make", [gfa_gfb_ldba, translated_gfa_gfb], ids=["hand", "translated"])
@settings(max_examples=20, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(1, 5))
def test_random_walks_match_the_definitions(make, seed: int, n: int) -> None:
    """Whatever labels a walk reads, q, reward, reset and 𝔸 follow Def. 6-7 and eq. 6."""
    stripes = [[(c // 2) % 3 for c in range(24)] for _ in range(3)]  # none, a, b stripes of 2 m
    lmap = grid_map(stripes, ("a", "b"), step_length_m=3.0, start=StartSpec("random-safe"))
    cfg = EnvConfig(r_pos=2.0, r_neg=-3.0, success_cycles=2, success_dwell=3)
    ldba = make()
    env = ProductEnv(ldba, lmap, num_envs=n, config=cfg, seed=seed)
    env.reset()
    labels = [env.label_classes(env.positions).tolist()]
    rows = []
    rng = np.random.default_rng(seed)
    for _ in range(30):
        s = env.step(rng.standard_normal((n, 2)) + 1e-6)
        labels.append(s.info["label"].tolist())
        rows.append(s)
    for i in range(n):
        want = oracle_replay(ldba, [lab[i] for lab in labels], ("a", "b"), (2.0, -3.0))
        got = [
            (int(s.q[i]), float(s.reward[i]), bool(s.info["reset"][i]), int(s.info["frontier"][i]))
            for s in rows
        ]
        assert got == [w[:4] for w in want]
        assert [int(s.info["resets"][i]) for s in rows] == [w[4] for w in want]
        assert [int(s.info["cycles"][i]) for s in rows] == [w[5] for w in want]
        cycles = [w[5] >= 2 for w in want]  # K = 2 cycles, then 3 steps out of N (or the limit)
        first = cycles.index(True) if any(cycles) else len(rows)
        dwelt = [
            t - first >= 3 or (t >= first and bool(s.truncated[i])) for t, s in enumerate(rows)
        ]
        assert [bool(s.success[i]) for s in rows] == dwelt


# ------------------------------------------------------------------ Melas scripted paths
def goto(env: ProductEnv, target_km: tuple[float, float]) -> np.ndarray:
    d = np.array(target_km) * KM - env.positions
    return d[:, ::-1]  # (dy, dx) = (sin, cos) scaled


def drive(env: ProductEnv, waypoints_km: list[tuple[float, float]], limit: int = 3000):
    """Head for each waypoint in turn (switching within 1.5 km); returns the Step records."""
    steps = []
    for w in waypoints_km:
        while np.hypot(*(env.positions[0] - np.array(w) * KM)) > 1.5 * KM:
            steps.append(env.step(goto(env, w)))
            assert len(steps) < limit
    return steps


def dot_centre(col: int, row: int) -> tuple[float, float]:
    """Centre (km) of a drawn dot's centre pixel on the Melas grid."""
    return ((col + 0.5) * 456.98 / 457, (row + 0.5) * 322.58 / 323)


T1_DOT, T2_DOT = dot_centre(407, 139), dot_centre(123, 223)
ROUTE = [T1_DOT, (187.0, 0.5), (24.5, 143.5), T2_DOT]  # clear of u and of the other t2 dots


def test_scripted_melas_mission_succeeds(melas: LabelledMap) -> None:
    env = ProductEnv(melas_ldba(), melas, num_envs=1, seed=3, config=EnvConfig(max_steps=5000))
    env.reset(starts=np.array([[440.0, 165.0]]) * KM)
    steps = drive(env, ROUTE)
    for _ in range(25):  # stay on t2: keep heading for the dot's centre
        steps.append(env.step(goto(env, T2_DOT)))
    qs = [int(s.q[0]) for s in steps]
    runs = [q for i, q in enumerate(qs) if i == 0 or q != qs[i - 1]]
    assert runs == [0, 1, 2]
    first = qs.index(2)
    rewards = [float(s.reward[0]) for s in steps]
    assert rewards == [0.0] * first + [1.0] * (len(steps) - first)  # r_p on every F1 visit
    assert not any(bool(s.terminated[0]) for s in steps)
    success = [bool(s.success[0]) for s in steps]
    k, dwell = EnvConfig().success_cycles, EnvConfig().success_dwell
    late = first + k - 1 + dwell  # K steps on t2 make K cycles; then 20 more out of N
    assert success == [False] * late + [True] * (len(steps) - late)
    cycles = [int(s.info["cycles"][0]) for s in steps]
    assert cycles == [0] * first + list(range(1, len(steps) - first + 1))
    reset = [bool(s.info["reset"][0]) for s in steps]
    assert reset == [False] * first + [True] * (len(steps) - first)  # one set: each visit a cycle
    assert int(steps[-1].info["resets"][0]) == len(steps) - first
    # leaving t2 afterwards falls into the sink N
    s = env.step(goto(env, (200.0, 250.0)))
    while int(s.q[0]) == 2:
        s = env.step(goto(env, (200.0, 250.0)))
    assert int(s.q[0]) == 3 and s.terminated[0] and s.reward[0] == -1.0 and not s.success[0]


def test_translated_melas_mission_matches_the_hand_built_automaton(melas: LabelledMap) -> None:
    ldba = translate(parse_file(Path(__file__).parents[1] / "specs" / "melas.ltl"), exclusive="all")
    traces = []
    for automaton in (melas_ldba(), ldba.ldba):
        env = ProductEnv(automaton, melas, num_envs=1, seed=3, config=EnvConfig(max_steps=5000))
        env.reset(starts=np.array([[440.0, 165.0]]) * KM)
        steps = drive(env, ROUTE) + [env.step(goto(env, (200.0, 250.0))) for _ in range(8)]
        traces.append(
            [(float(s.reward[0]), bool(s.terminated[0]), bool(s.success[0])) for s in steps]
        )
    assert traces[0] == traces[1]
    assert traces[0][-1] == (-1.0, True, False)  # left t2 towards the south: the sink


def test_melas_truncates_at_the_limit_with_success(melas: LabelledMap) -> None:
    env = ProductEnv(melas_ldba(), melas, num_envs=1, seed=3, config=EnvConfig(max_steps=5000))
    env.reset(starts=np.array([[440.0, 165.0]]) * KM)
    n = len(drive(env, ROUTE))
    env2 = ProductEnv(melas_ldba(), melas, num_envs=1, seed=3, config=EnvConfig(max_steps=n + 10))
    env2.reset(starts=np.array([[440.0, 165.0]]) * KM)
    steps = drive(env2, ROUTE)
    while len(steps) < n + 10:
        steps.append(env2.step(goto(env2, T2_DOT)))
    assert [bool(s.truncated[0]) for s in steps].index(True) == n + 9
    assert steps[-1].success[0] and not steps[-1].terminated[0]


def test_melas_unsafe_slope_terminates(melas: LabelledMap) -> None:
    env = ProductEnv(melas_ldba(), melas, num_envs=1, seed=0)
    env.reset(starts=np.array([[240.0, 170.0]]) * KM)
    steps = [env.step(goto(env, (200.0, 155.0))) for _ in range(60)]
    done = [bool(s.terminated[0]) for s in steps].index(True)
    assert int(steps[done].q[0]) == 3 and steps[done].reward[0] == -1.0
    assert int(steps[done].info["label"][0]) == melas.label_index("u")
    assert all(float(s.reward[0]) == 0.0 for s in steps[:done])
    assert not any(bool(s.success[0]) for s in steps)


def test_melas_t2_before_t1_is_a_dead_end(melas: LabelledMap) -> None:
    env = ProductEnv(melas_ldba(), melas, num_envs=1, seed=0)
    start = np.array(dot_centre(101, 180)) + np.array([8.0, 0.0])
    env.reset(starts=start[None] * KM)
    steps = [env.step(goto(env, dot_centre(101, 180))) for _ in range(20)]
    done = [bool(s.terminated[0]) for s in steps].index(True)
    assert int(steps[done].info["label"][0]) == melas.label_index("t2")
    assert int(steps[done].q[0]) == 3


def test_random_safe_starts_avoid_sink_labels(melas: LabelledMap) -> None:
    env = ProductEnv(melas_ldba(), melas, num_envs=4096, seed=1)
    _, q = env.reset()
    labels = melas.label_at(env.positions)
    assert not np.isin(labels, [melas.label_index("u"), melas.label_index("t2")]).any()
    assert set(q.tolist()) <= {0, 1} and (q == 1).sum() == (labels == melas.label_index("t1")).sum()
    assert (env.positions >= 0).all() and (env.positions[:, 0] <= melas.width_m).all()
    obs, _ = env.reset_done(np.arange(4096) % 2 == 0)
    assert obs.dtype == np.float32 and obs.shape == (4096, 2) and np.abs(obs).max() <= 1.0


def test_exploring_starts_cover_every_live_state_off_its_sink_labels(melas: LabelledMap) -> None:
    env = ProductEnv(melas_ldba(), melas, num_envs=3000, seed=2)
    env.reset()
    assert env.exploring_states.tolist() == [0, 1, 2]
    chosen = np.arange(3000) % 4 - 1  # -1: the map's start rule
    explore = chosen >= 0
    before = env.positions.copy()
    _, q = env.reset_done(np.ones(3000, bool), chosen)
    labels = melas.label_at(env.positions)
    assert set(q[chosen == 2].tolist()) == {2}  # the accepting loop, only ever on t2
    assert set(q[chosen == 1].tolist()) == {1, 2}  # waiting for t2, or landed on it
    assert set(q[chosen == 0].tolist()) <= {0, 1}
    assert (labels[q == 2] == melas.label_index("t2")).all()
    assert not (labels[explore] == melas.label_index("u")).any()
    assert set(q[~explore].tolist()) <= {0, 1}  # the others keep the map's start rule
    assert not np.array_equal(before, env.positions)
    with pytest.raises(ValueError, match="no exploring start"):
        env.reset_done(np.ones(3000, bool), np.full(3000, 3))  # the sink


@pytest.mark.parametrize("share", [1.0, 0.5])
def test_focused_exploring_starts_land_near_their_points_on_live_pixels(
    melas: LabelledMap, share: float
) -> None:
    env = ProductEnv(melas_ldba(), melas, num_envs=2000, seed=2)
    env.reset()
    point = np.array([[150_000.0, 190_000.0]])  # in the canyon
    env.focus_exploring({0: point, 1: np.zeros((0, 2))}, share, radius_m=8_000.0)
    chosen = np.arange(2000) % 2  # half in q0 (focused), half in q1 (no points: uniform)
    env.reset_done(np.ones(2000, bool), chosen)
    near = np.abs(env.positions - point).max(axis=1) <= 9_000.0  # the radius, plus a pixel
    assert near[chosen == 0].mean() >= share - 0.05
    assert near[chosen == 1].mean() < 0.05  # q1 keeps the draw over the whole map
    labels = melas.label_at(env.positions[chosen == 0])
    assert not (labels == melas.label_index("u")).any()  # still only where q0 stays alive
    copy = ProductEnv(melas_ldba(), melas, num_envs=2000, seed=99)
    copy.load_state(env.state())  # the focus travels in the data-only state
    env.reset_done(np.ones(2000, bool), chosen)
    copy.reset_done(np.ones(2000, bool), chosen)
    assert np.array_equal(copy.positions, env.positions)


def test_same_seed_same_episode(melas: LabelledMap) -> None:
    actions = np.random.default_rng(0).standard_normal((200, 1, 2))

    def run(seed: int) -> list[tuple]:
        env = ProductEnv(melas_ldba(), melas, num_envs=1, seed=seed)
        env.reset()
        out = []
        for a in actions:
            s = env.step(a)
            out.append((s.obs.tolist(), s.q.tolist(), s.reward.tolist(), s.info["label"].tolist()))
        return out

    assert run(7) == run(7)
    assert run(7) != run(8)


# ------------------------------------------------------------------ Victoria fixed start
def victoria_ldba() -> LDBA:
    """Fig. 4 made exact: state i waits for t_{i+1}; 12 stays on t12; 13 is the sink."""
    names = [f"t{k}" for k in range(1, 13)] + ["u"]
    al = Alphabet(tuple(names), frozenset(names))
    t = [al.ap(f"t{k}") for k in range(1, 13)]
    u = al.ap("u")
    edges = []
    for i in range(12):
        bad = u | (t[11] if i < 11 else al.false)
        edges += [(i, i + 1, t[i]), (i, 13, bad), (i, i, al.negate(t[i] | bad))]
    edges += [(12, 12, t[11]), (12, 13, al.negate(t[11])), (13, 13, al.true)]
    aut = Automaton.build(al, 14, [0], edges, [[12]])
    return LDBA(aut, q_n=frozenset(), q_d=frozenset(range(14)), sinks=frozenset({13}))


def test_victoria_starts_on_t1_which_is_read() -> None:
    vic = load_map(MAPS / "victoria.toml")
    env = ProductEnv(victoria_ldba(), vic, num_envs=16, seed=0)
    _, q = env.reset()
    assert q.tolist() == [1] * 16 and np.allclose(env.positions, vic.start.point)
    assert accepting_region(victoria_ldba()) == frozenset({12})
    on_u = np.argwhere(vic.labels == vic.label_index("u"))[0]
    bad = dataclasses.replace(vic, start=StartSpec("point", point=(on_u[1] + 0.5, on_u[0] + 0.5)))
    with pytest.raises(MapError, match="lies on label 'u', which sends the automaton to a non"):
        ProductEnv(victoria_ldba(), bad, num_envs=1)


def test_map_must_bind_every_formula_proposition(melas: LabelledMap) -> None:
    partial = dataclasses.replace(melas, propositions=("t1", "t2", "w"))
    with pytest.raises(MapError, match="proposition 'u' is bound by no label"):
        ProductEnv(melas_ldba(), partial, num_envs=1)
    extra = dataclasses.replace(melas, propositions=("t1", "t2", "u", "w"))
    with pytest.warns(MapWarning, match="label 'w' is not used by the formula"):
        ProductEnv(melas_ldba(), extra, num_envs=1)


# ------------------------------------------------------------------ ε-edges (F G a)
def test_epsilon_choice_is_exposed_and_executed() -> None:
    lmap = grid_map([[1, 1, 0]], ("a",))  # a | a | none
    once = EnvConfig(success_cycles=1, success_dwell=0)
    env = ProductEnv(fga_ldba(), lmap, num_envs=2, seed=0, config=once)
    env.rover.rng = FullSteps()  # type: ignore[assignment]
    assert env.epsilon_counts.tolist() == [1, 0, 0] and env.max_epsilon == 1
    _, q = env.reset()
    assert q.tolist() == [0, 0]
    s = env.step(np.tile(RIGHT, (2, 1)), np.array([1, 0]))  # rover 0 jumps, rover 1 moves
    assert s.q.tolist() == [1, 0]
    assert env.positions[0].tolist() == [0.5, 0.5] and env.positions[1].tolist() == [1.5, 0.5]
    assert s.reward.tolist() == [1.0, 0.0] and s.info["reset"].tolist() == [True, False]
    assert s.success.tolist() == [True, False]
    with pytest.raises(ValueError, match="ε-choice 1 at automaton state 1, which has 0"):
        env.step(np.tile(RIGHT, (2, 1)), np.array([1, 0]))
    s = env.step(np.tile(RIGHT, (2, 1)))  # rover 0 stays on a, rover 1 moves
    s = env.step(np.tile(RIGHT, (2, 1)))  # rover 0 leaves a: sink
    assert s.q.tolist() == [2, 0] and s.terminated.tolist() == [True, False]
    assert s.reward.tolist() == [-1.0, 0.0]


def test_single_rover_epsilon_matches_batched_path() -> None:
    lmap = grid_map([[1, 1, 0]], ("a",))
    env = ProductEnv(fga_ldba(), lmap, num_envs=1, seed=0)
    env.reset()
    s = env.step(RIGHT, np.array([1]))
    assert s.q.tolist() == [1] and env.positions[0].tolist() == [0.5, 0.5]
    with pytest.raises(ValueError, match="ε-choice 1 at automaton state 1"):
        env.step(RIGHT, np.array([1]))


def test_config_validation() -> None:
    with pytest.raises(ConfigError, match="r_neg must be negative"):
        EnvConfig(r_neg=0.0)
    with pytest.raises(ConfigError, match="success_cycles"):
        EnvConfig(success_cycles=0)


def test_region_starts_stay_in_the_region_and_off_sink_labels() -> None:
    labels = [[0] * 10 for _ in range(10)]
    for r in range(10):
        labels[r][3] = 2  # a u column through the region
    lmap = grid_map(labels, ("t1", "u"), start=StartSpec("region", region=(1.0, 2.0, 6.0, 5.0)))
    al = Alphabet.of(["u"])  # G !u: the map's t1 is not read
    edges = [(0, 0, al.negate(al.ap("u"))), (0, 1, al.ap("u")), (1, 1, al.true)]
    ldba = LDBA(
        Automaton.build(al, 2, [0], edges, [[0]]),
        q_n=frozenset(),
        q_d=frozenset({0, 1}),
        sinks=frozenset({1}),
    )
    with pytest.warns(MapWarning, match="'t1' is not used"):
        env = ProductEnv(ldba, lmap, num_envs=2000, seed=0)
    env.reset()
    x, y = env.positions[:, 0], env.positions[:, 1]
    assert ((x >= 1) & (x <= 6) & (y >= 2) & (y <= 5)).all()
    assert not (lmap.label_at(env.positions) == 2).any()
    assert (x < 3).any() and (x >= 4).any()


def test_scripted_victoria_traverse_round_the_bay_succeeds_and_the_shortcut_fails() -> None:
    vic = load_map(MAPS / "victoria.toml")
    ldba = translate(parse_file(MAPS.parent / "victoria.ltl"), exclusive="all").ldba
    rows, cols = vic.shape

    def metres(px: tuple[float, float]) -> np.ndarray:
        return np.array([px[0] * vic.width_m / cols, px[1] * vic.height_m / rows])

    centres = []
    for k in range(1, 13):
        r, c = np.nonzero(vic.labels == vic.label_index(f"t{k}"))
        centres.append(metres((c.mean() + 0.5, r.mean() + 0.5)))
    bay_detour = [metres((184.5, 33.5)), metres((227.5, 13.5))]  # round the inlet's tip

    def run(route: list[np.ndarray]) -> list:
        once = EnvConfig(success_cycles=1, success_dwell=0)
        env = ProductEnv(ldba, vic, num_envs=1, seed=11, config=once)
        env.reset()
        steps = []
        for w in route:
            while np.hypot(*(env.positions[0] - w)) > 3.0 and not (
                steps and steps[-1].terminated[0]
            ):
                steps.append(env.step((w - env.positions)[:, ::-1]))
                assert len(steps) < vic.max_steps
        return steps

    steps = run(centres[1:7] + bay_detour + centres[7:])
    labels = [int(s.info["label"][0]) for s in steps]
    seen = [lab for i, lab in enumerate(labels) if lab and (i == 0 or lab != labels[i - 1])]
    assert seen == [vic.label_index(f"t{k}") for k in range(1, 13)]
    qs = [int(s.q[0]) for s in steps]
    assert (
        len({q for i, q in enumerate(qs) if i == 0 or q != qs[i - 1]}) == 12
    )  # one state per target reached
    assert not any(bool(s.terminated[0]) for s in steps) and steps[-1].success[0]
    assert float(steps[-1].reward[0]) == 1.0
    shortcut = run(centres[1:8])  # straight from t7 to t8: across Bottomless Bay
    assert shortcut[-1].terminated[0] and float(shortcut[-1].reward[0]) == -1.0
    assert int(shortcut[-1].info["label"][0]) == vic.label_index("u")


def test_success_waits_for_the_dwell_and_a_sink_inside_it_fails() -> None:
    """F G a with one cycle and success_dwell = 2: success two steps after the ε-jump, never if N
    comes first."""
    lmap = grid_map([[1, 1, 0]], ("a",))  # a | a | none
    cfg = EnvConfig(success_cycles=1, success_dwell=2)
    env = ProductEnv(fga_ldba(), lmap, num_envs=2, seed=0, config=cfg)
    env.rover.rng = FullSteps()  # type: ignore[assignment]
    env.reset()
    flags = []
    for eps in ([1, 1], [0, 0], [0, 0], [0, 0]):  # both jump; rover 0 waits, rover 1 walks out
        left = np.array([[0.0, -1.0], RIGHT[0]], dtype=np.float32)
        s = env.step(left, np.array(eps))
        flags.append((s.success.tolist(), s.terminated.tolist()))
    assert [f[0][0] for f in flags] == [False, False, True, True]  # dwell 0, 1, 2, 3
    assert flags[1] == ([False, False], [False, False])
    assert any(f[1][1] for f in flags) and not any(f[0][1] for f in flags)


def test_exploring_starts_cover_states_entered_by_a_jump_without_reading_the_label() -> None:
    """F G a's accepting state q1 is reached by an ε-jump from anywhere q0 lives, so its
    exploring starts cover the whole map; off a they are in q1, not yet in the sink."""
    lmap = grid_map([[0, 0, 1, 1]] * 2, ("a",), start=StartSpec("random-safe"))
    env = ProductEnv(fga_ldba(), lmap, num_envs=400, seed=1)
    env.reset()
    _, q = env.reset_done(np.ones(400, bool), np.full(400, 1))
    assert (q == 1).all() and not env.sinks[q].any()
    on_a = env.label_classes(env.positions) == 1
    assert 0.3 < on_a.mean() < 0.7  # both halves of the map
    s = env.step(np.tile(LEFT, (400, 1)))  # one step west
    assert s.terminated[~on_a].all()  # off a, a move that stays off a falls into the sink


def test_the_data_only_state_continues_the_environment_bit_for_bit(melas) -> None:
    env = ProductEnv(melas_ldba(), melas, num_envs=4, seed=0)
    env.reset()
    env.step(np.tile(RIGHT, (4, 1)))
    state = env.state()
    assert all(isinstance(v, np.ndarray | dict | float) for v in state.values())
    copy = ProductEnv(melas_ldba(), melas, num_envs=4, seed=7)  # another seed: state wins
    copy.reset()
    copy.load_state(state)
    for _ in range(5):
        a, b = env.step(np.tile(RIGHT, (4, 1))), copy.step(np.tile(RIGHT, (4, 1)))
        assert np.array_equal(a.obs, b.obs) and np.array_equal(a.q, b.q)
    with pytest.raises(ValueError, match="shape"):
        ProductEnv(melas_ldba(), melas, num_envs=3, seed=0).load_state(state)
