"""The on-the-fly product of the rover MDP and an LDBA (paper, Def. 6), batched over N rovers.

The product is never built: each rover carries (s, q) and, after a move to s', the
automaton reads the map label, q' = Δ(q, L(s')). The reward is eq. 6 — r_p when q' is
in the accepting frontier 𝔸, r_n when q' is in the sink set N, 0 otherwise — followed
by 𝔸 ← Acc(q', 𝔸) (Def. 7, from ``ltlsynth.env.frontier``). Everything the step
needs is precomputed into flat numpy tables over the combined index z = q·|𝔽| + φ
(φ numbers the reachable frontiers) and the input symbol — a label class, or an
ε-choice — so one step of N rovers is a few vectorised gathers. See docs/environment.md.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np

from ltlsynth.automata.analysis.graph import accepting_sccs
from ltlsynth.automata.model.alphabet import Alphabet
from ltlsynth.automata.model.ldba import LDBA
from ltlsynth.env import frontier
from ltlsynth.env.config import EnvConfig
from ltlsynth.env.maps import LabelledMap
from ltlsynth.env.rover import Rover, move, normalise_headings
from ltlsynth.errors import MapError

__all__ = [
    "ProductEnv",
    "ProductTables",
    "Step",
    "accepting_region",
    "build_tables",
    "class_letters",
]


class Step(NamedTuple):
    """What one ``ProductEnv.step`` returns, all arrays over the N rovers."""

    obs: np.ndarray
    q: np.ndarray
    reward: np.ndarray
    terminated: np.ndarray
    truncated: np.ndarray
    success: np.ndarray
    info: dict[str, np.ndarray]


@dataclass(frozen=True, eq=False)
class ProductTables:
    """The LDBA compiled against a map's label classes, flat for vectorised lookup.

    ``num_symbols`` = P + 1 + max ε-count: symbols 0..P are label classes (0 = none),
    P + e is "take the e-th ε-edge". Per (z, symbol) entry k = z·num_symbols + symbol:
    ``next_z`` (-1 where no such ε-edge), ``in_frontier`` (q' ∈ 𝔸, the r_p case),
    ``reset`` (the move visits the last sets of 𝔸: one full accepting cycle).
    Per z: ``q_of_z``, ``sink_of_z``, ``region_of_z`` and ``frontier_bits`` [Z, f]; per
    automaton state q: ``set_bits``, the bitmask of the accepting sets F_j that hold q.
    """

    num_states: int
    num_classes: int
    num_frontiers: int
    num_symbols: int
    initial_z: int
    delta: np.ndarray
    epsilon_counts: np.ndarray
    sinks: np.ndarray
    region: np.ndarray
    frontier_masks: np.ndarray
    next_z: np.ndarray
    in_frontier: np.ndarray
    sink_next: np.ndarray
    reset: np.ndarray
    q_of_z: np.ndarray
    sink_of_z: np.ndarray
    region_of_z: np.ndarray
    frontier_bits: np.ndarray
    set_bits: np.ndarray

    @property
    def num_sets(self) -> int:
        """f: the number of accepting sets."""
        return int(self.frontier_bits.shape[1])


def accepting_region(ldba: LDBA) -> frozenset[int]:
    """States of the accepting SCCs: strongly connected, with an internal edge, meeting every F_j.

    A run can stay inside such a component forever while visiting every accepting set,
    so "q' is in the accepting region" is our test for "the property is still satisfiable
    without leaving it" (the success rule of docs/environment.md).
    """
    return frozenset().union(*accepting_sccs(ldba.automaton))


def class_letters(alphabet: Alphabet, classes: Sequence[frozenset[str]]) -> list[int]:
    """The letter of each label class (the propositions it carries); a legend proposition
    the automaton does not read is left out of it."""
    return [alphabet.index(tuple(name for name in alphabet.aps if name in c)) for c in classes]


def build_tables(ldba: LDBA, classes: Sequence[frozenset[str]]) -> ProductTables:
    """Compile the LDBA against the map's label classes (``LabelledMap.classes``)."""
    n = ldba.num_states
    num_classes = len(classes)
    letters = class_letters(ldba.alphabet, classes)
    delta = np.array([[ldba.delta(q, k) for k in letters] for q in range(n)], dtype=np.int64)
    eps = [ldba.epsilon_targets(q) for q in range(n)]
    epsilon_counts = np.array([len(t) for t in eps], dtype=np.int64)
    max_eps = int(epsilon_counts.max(initial=0))
    sinks = np.zeros(n, dtype=bool)
    sinks[list(ldba.sinks)] = True
    region = np.zeros(n, dtype=bool)
    region[list(accepting_region(ldba))] = True
    f = len(ldba.acceptance)

    init = frontier.initial_frontier(ldba)
    values = [init]
    index = {init: 0}
    succ: dict[tuple[int, int], tuple[int, bool]] = {}  # (q', φ) -> (φ', reset)
    i = 0
    while i < len(values):
        for q in range(n):
            st = frontier.step(ldba, q, values[i])
            if st.frontier not in index:
                index[st.frontier] = len(values)
                values.append(st.frontier)
            succ[q, i] = (index[st.frontier], st.reset)
        i += 1
    nf = len(values)
    masks = np.array([sum(1 << j for j in v) for v in values], dtype=np.int64)
    front = np.array([[frontier.in_frontier(ldba, q, v) for v in values] for q in range(n)])
    resets = np.array([[succ[q, fid][1] for fid in range(nf)] for q in range(n)], dtype=bool)

    num_symbols = num_classes + max_eps
    nz = n * nf
    next_z = np.full((nz, num_symbols), -1, dtype=np.int64)
    for q in range(n):
        targets = list(delta[q]) + list(eps[q])
        for fid in range(nf):
            z = q * nf + fid
            for sym, q2 in enumerate(targets):
                next_z[z, sym] = q2 * nf + succ[int(q2), fid][0]
    valid = next_z >= 0
    q_next = np.where(valid, next_z // nf, 0)
    fid_before = np.repeat(np.arange(nz) % nf, num_symbols).reshape(nz, num_symbols)
    in_frontier = valid & front[q_next, fid_before]
    reset = valid & resets[q_next, fid_before]
    q_of_z = np.repeat(np.arange(n, dtype=np.int64), nf)
    bits = ((masks[:, None] >> np.arange(f)) & 1).astype(np.float32)
    return ProductTables(
        num_states=n,
        num_classes=num_classes,
        num_frontiers=nf,
        num_symbols=num_symbols,
        initial_z=ldba.initial * nf,
        delta=delta,
        epsilon_counts=epsilon_counts,
        sinks=sinks,
        region=region,
        frontier_masks=masks,
        next_z=next_z.ravel(),
        in_frontier=in_frontier.ravel(),
        sink_next=(valid & sinks[q_next]).ravel(),
        reset=reset.ravel(),
        q_of_z=q_of_z,
        sink_of_z=sinks[q_of_z],
        region_of_z=region[q_of_z],
        frontier_bits=np.tile(bits, (n, 1)),
        set_bits=np.array(
            [sum(1 << j for j, fj in enumerate(ldba.acceptance) if q in fj) for q in range(n)],
            dtype=np.int64,
        ),
    )


class ProductEnv:
    """N rovers on a labelled map, each tracking its LDBA state and accepting frontier.

    ``step(action, epsilon)`` moves every rover (or, where ``epsilon[i] = k ≥ 1``, takes the
    k-th ε-edge of its automaton state instead), reads the labels, advances the automaton,
    and returns eq. 6's reward, sink termination, step-limit truncation and the success
    flag. It never resets by itself: call ``reset_done``.
    """

    action_dim: int = 2

    def __init__(
        self,
        ldba: LDBA,
        lmap: LabelledMap,
        *,
        num_envs: int,
        config: EnvConfig | None = None,
        seed: int | None = None,
    ) -> None:
        if num_envs < 1:
            raise ValueError(f"num_envs must be ≥ 1, got {num_envs}")
        config = config or EnvConfig()
        lmap.check_propositions(ldba.alphabet.aps)
        self.ldba = ldba
        self.map = lmap
        self.config = config
        self.num_envs = int(num_envs)
        self.tables = t = build_tables(ldba, lmap.classes)
        self.num_states = t.num_states
        self.epsilon_counts = t.epsilon_counts
        self.max_epsilon = int(t.epsilon_counts.max(initial=0))
        self.sinks = t.sinks
        self.num_sets = t.num_sets
        self.obs_dim = 2 + (self.num_sets if self.num_sets > 1 else 0)
        self.max_steps = int(config.max_steps or lmap.max_steps)
        self.rover = Rover(
            lmap.width_m,
            lmap.height_m,
            lmap.step_length_m,
            disturbance=config.disturbance,
            seed=seed,
        )
        rows, cols = lmap.shape
        self._cols = cols
        self._sx = cols / lmap.width_m
        self._sy = rows / lmap.height_m
        self._labels_flat = np.ascontiguousarray(lmap.labels.ravel())  # one byte per pixel
        self._obs_scale = np.array([2.0 / lmap.width_m, 2.0 / lmap.height_m])
        self._reward = np.where(
            t.in_frontier, np.float32(config.r_pos), np.where(t.sink_next, config.r_neg, 0.0)
        ).astype(np.float32)
        self._safe_classes = self._alive_classes(t.initial_z)
        self._safe_pixels = self._start_pixels()
        self._explore_pixels: dict[int, np.ndarray] | None = None  # built on first use
        self._focus: dict[int, np.ndarray] = {}  # per state: pixels some exploring starts prefer
        self._focus_share = 0.0
        self.positions = np.zeros((self.num_envs, 2))
        self._z = np.full(self.num_envs, t.initial_z, dtype=np.int64)
        self.steps = np.zeros(self.num_envs, dtype=np.int64)
        self.resets = np.zeros(self.num_envs, dtype=np.int64)
        self.dwell = np.full(self.num_envs, -1, dtype=np.int64)  # steps since the K-th cycle
        self.cycles = np.zeros(self.num_envs, dtype=np.int64)  # full accepting cycles made
        self._cycle_mask = np.zeros(self.num_envs, dtype=np.int64)  # sets visited this cycle
        self._all_sets = (1 << self.num_sets) - 1

    # ----------------------------------------------------------------- state views
    @property
    def q(self) -> np.ndarray:
        """Current automaton state of every rover, int64 [N]."""
        return self.tables.q_of_z[self._z]

    @property
    def frontier(self) -> np.ndarray:
        """Current accepting frontier of every rover as a bitmask over F_1..F_f, int64 [N]."""
        return self.tables.frontier_masks[self._z % self.tables.num_frontiers]

    @property
    def product_state(self) -> np.ndarray:
        """Combined index z = q·|𝔽| + φ of every rover (``ProductTables``), int64 [N]."""
        return self._z.copy()

    @property
    def frontier_index(self) -> np.ndarray:
        """Index φ of every rover's frontier among the reachable ones, [N]."""
        return self._z % self.tables.num_frontiers

    def observe(self) -> np.ndarray:
        """Observation of the current state: (x, y) in [-1, 1] (+ frontier bits when f > 1)."""
        obs = np.empty((self.num_envs, self.obs_dim), dtype=np.float32)
        obs[:, :2] = self.positions * self._obs_scale - 1.0
        if self.obs_dim > 2:
            obs[:, 2:] = self.tables.frontier_bits[self._z]
        return obs

    def label_classes(self, positions: np.ndarray) -> np.ndarray:
        """Map label class (0 = none) under positions [N, 2] in metres (the maps pixel rule)."""
        return self.map.label_at(positions)

    # ----------------------------------------------------------------- reset
    def reset(
        self, seed: int | None = None, starts: np.ndarray | None = None
    ) -> tuple[np.ndarray, np.ndarray]:
        """All rovers to fresh starts (the map's StartSpec, or ``starts`` [N, 2] metres).

        The automaton reads the start label: q_0' = Δ(q_0, L(s_0)), 𝔸 = Acc(q_0', 𝔸_0) (no
        reward). Returns (obs float32 [N, obs_dim], q int64 [N]).
        """
        if seed is not None:
            self.rover.reseed(seed)
        self._reset_where(np.ones(self.num_envs, dtype=bool), starts)
        return self.observe(), self.q

    def reset_done(
        self, done: np.ndarray, start_states: np.ndarray | None = None
    ) -> tuple[np.ndarray, np.ndarray]:
        """Reset the rovers where ``done`` (bool [N]) is true; returns (obs, q) of all rovers.

        ``start_states`` (int [N], optional) asks for exploring starts: where it holds a live
        automaton state q (one of ``exploring_states``) instead of -1, the rover starts in q at a
        random point of the whole map whose label keeps q out of the sink, and the automaton
        reads that label from q as usual; elsewhere the map's start rule applies.
        """
        done = np.asarray(done, dtype=bool).reshape(self.num_envs)
        if done.any():
            chosen = None
            if start_states is not None:
                chosen = np.asarray(start_states, dtype=np.int64).reshape(-1)[done]
            self._reset_where(done, None, chosen)
        return self.observe(), self.q

    @property
    def reward_range(self) -> tuple[float, float]:
        """(r_n, r_p) of eq. 6: every reward a step gives lies in this range."""
        return (self.config.r_neg, self.config.r_pos)

    @property
    def exploring_states(self) -> np.ndarray:
        """Live automaton states an exploring start can use (some map pixel keeps them alive)."""
        return np.array(sorted(self._exploring_pixels()), dtype=np.int64)

    def state(self) -> dict[str, Any]:
        """The rovers' changing state as plain data (arrays, numbers, the random generator's
        state): with the LDBA, map and config it rebuilds this environment (``load_state``)."""
        return {
            "positions": self.positions.copy(),
            "z": self._z.copy(),
            "steps": self.steps.copy(),
            "resets": self.resets.copy(),
            "dwell": self.dwell.copy(),
            "cycles": self.cycles.copy(),
            "cycle_mask": self._cycle_mask.copy(),
            "focus": {int(q): p.copy() for q, p in self._focus.items()},
            "focus_share": self._focus_share,
            "rng": self.rover.rng.bit_generator.state,
        }

    def load_state(self, state: dict[str, Any]) -> None:
        """Restore ``state()`` into an environment built from the same LDBA, map and config;
        ValueError when its shapes do not fit this one."""
        for key, dst in (
            ("positions", self.positions),
            ("z", self._z),
            ("steps", self.steps),
            ("resets", self.resets),
            ("dwell", self.dwell),
            ("cycles", self.cycles),
            ("cycle_mask", self._cycle_mask),
        ):
            src = np.asarray(state[key])
            if src.shape != dst.shape:
                raise ValueError(f"environment {key}: shape {src.shape} != {dst.shape}")
            dst[...] = src
        if (self._z < 0).any() or (self._z >= self.tables.q_of_z.size).any():
            raise ValueError("environment z: product states outside this automaton's tables")
        self._focus = {int(q): np.asarray(p, dtype=np.int64) for q, p in state["focus"].items()}
        self._focus_share = float(state["focus_share"])
        self.rover.rng.bit_generator.state = state["rng"]

    def focus_exploring(self, points: dict[int, np.ndarray], share: float, radius_m: float) -> None:
        """Send a ``share`` of each automaton state q's exploring starts to within ``radius_m``
        of ``points[q]`` (metres [K, 2]; on pixels that keep q alive), the rest over the whole
        map as before; a state without points (or none alive there) keeps the uniform draw."""
        rows, cols = self.map.shape
        r_col, r_row = int(radius_m * self._sx), int(radius_m * self._sy)
        dc, dr = np.meshgrid(np.arange(-r_col, r_col + 1), np.arange(-r_row, r_row + 1))
        focus = {}
        for q, pts in points.items():
            alive = self._exploring_pixels().get(int(q))
            if alive is None or len(pts) == 0:
                continue
            row, col = self.map.pixel_of(pts)
            cc, rr = col[:, None] + dc.ravel(), row[:, None] + dr.ravel()
            inside = (cc >= 0) & (cc < cols) & (rr >= 0) & (rr < rows)
            near = np.intersect1d(np.unique((rr * cols + cc)[inside]), alive)
            if near.size:
                focus[int(q)] = near
        self._focus, self._focus_share = focus, float(share)

    def _reset_where(
        self, where: np.ndarray, starts: np.ndarray | None, chosen: np.ndarray | None = None
    ) -> None:
        k = int(where.sum())
        if starts is not None:
            pts = np.asarray(starts, dtype=np.float64).reshape(-1, 2)
            if pts.shape[0] != self.num_envs:
                raise ValueError(f"starts must be [{self.num_envs}, 2], got {list(pts.shape)}")
            pts = pts[where]
            inside = (
                (pts[:, 0] >= 0)
                & (pts[:, 0] <= self.map.width_m)
                & (pts[:, 1] >= 0)
                & (pts[:, 1] <= self.map.height_m)
            )
            if not inside.all():
                raise ValueError(f"start {pts[~inside][0].tolist()} m is outside the map")
        else:
            pts = self._draw_starts(k)
        t = self.tables
        z0 = np.full(k, t.initial_z, dtype=np.int64)
        if chosen is not None and (chosen >= 0).any():
            ex = chosen >= 0
            z0[ex], pts[ex] = self._draw_exploring(chosen[ex])
        label = self._labels_at(pts)
        z = z0 * t.num_symbols + label
        first = t.next_z[z]
        if chosen is not None:  # an exploring start that only a jump reaches reads no label
            jumped = (chosen >= 0) & t.sink_of_z[first]
            first[jumped] = z0[jumped]
        self._z[where] = first
        self.positions[where] = pts
        self.steps[where] = 0
        self.resets[where] = t.reset[z]
        self.cycles[where] = 0  # only the path's own moves make accepting cycles
        self._cycle_mask[where] = 0
        self.dwell[where] = -1

    def _start_pixels(self) -> np.ndarray | None:
        """Flat indices of the pixels random starts may use; MapError for an unsafe fixed start."""
        lm, spec = self.map, self.map.start
        if spec.kind == "point":
            assert spec.point is not None
            c = int(lm.label_at(np.array(spec.point)))
            if not self._safe_classes[c]:
                raise MapError(
                    f"{lm.legend_path}: start point {lm.format_point(spec.point)} lies on label "
                    f"{lm.class_name(c)!r}, which sends the automaton to a non-accepting sink"
                )
            return None
        rows, cols = lm.shape
        ok = self._safe_classes[lm.labels]
        if spec.kind == "region":
            assert spec.region is not None
            x0, y0, x1, y1 = spec.region
            cx = (np.arange(cols) + 0.5) / self._sx
            cy = (np.arange(rows) + 0.5) / self._sy
            ok &= ((cy >= y0) & (cy <= y1))[:, None] & ((cx >= x0) & (cx <= x1))[None, :]
        pixels = np.flatnonzero(ok.ravel())
        if pixels.size == 0:
            raise MapError(
                f"{lm.legend_path}: no safe start pixel: every candidate start lies on a label "
                "that sends the automaton to a non-accepting sink"
            )
        return pixels

    def _draw_starts(self, k: int) -> np.ndarray:
        spec = self.map.start
        if spec.kind == "point":
            assert spec.point is not None
            return np.tile(np.array(spec.point, dtype=np.float64), (k, 1))
        assert self._safe_pixels is not None
        rng = self.rover.rng
        pts = self._points_in(self._safe_pixels[rng.integers(0, self._safe_pixels.size, size=k)])
        if spec.kind == "region":
            assert spec.region is not None
            x0, y0, x1, y1 = spec.region
            np.clip(pts[:, 0], x0, x1, out=pts[:, 0])
            np.clip(pts[:, 1], y0, y1, out=pts[:, 1])
        return pts

    def _points_in(self, pix: np.ndarray) -> np.ndarray:
        """A uniformly random point (metres) inside each of the flat pixel indices ``pix``."""
        u = self.rover.rng.random((pix.size, 2))
        pts = np.empty((pix.size, 2))
        pts[:, 0] = (pix % self._cols + u[:, 0]) / self._sx
        pts[:, 1] = (pix // self._cols + u[:, 1]) / self._sy
        np.minimum(pts[:, 0], self.map.width_m, out=pts[:, 0])
        np.minimum(pts[:, 1], self.map.height_m, out=pts[:, 1])
        return pts

    def _alive_classes(self, z: int) -> np.ndarray:
        """bool per label class: reading it from product state z does not lead into a sink."""
        t = self.tables
        return ~t.sink_of_z[t.next_z[z * t.num_symbols + np.arange(t.num_classes)]]

    def _exploring_pixels(self) -> dict[int, np.ndarray]:
        """Per live automaton state q: the flat pixels where a rover can be in q — those whose
        label, read from q, avoids the sink (arrival by a move), and those where a live state
        with an ε-edge to q is alive (arrival by a jump, which reads no label: F G home's
        accepting state off home, whose values the jump's choice needs)."""
        if self._explore_pixels is None:
            t = self.tables
            classes = self.map.labels.ravel()
            live = np.flatnonzero(~t.sinks)
            alive = {int(q): self._alive_classes(q * t.num_frontiers)[classes] for q in live}
            pixels = {}
            for q in live:
                here = alive[int(q)].copy()
                for src in live:
                    if int(q) in self.ldba.epsilon_targets(int(src)):
                        here |= alive[int(src)]
                if here.any():
                    pixels[int(q)] = np.flatnonzero(here)
            self._explore_pixels = pixels
        return self._explore_pixels

    def _draw_exploring(self, states: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Exploring starts in automaton ``states`` [k]: (z before reading the start label,
        points [k, 2] metres)."""
        pixels = self._exploring_pixels()
        unknown = sorted(set(states.tolist()) - set(pixels))
        if unknown:
            raise ValueError(f"automaton state {unknown[0]} has no exploring start on this map")
        rng = self.rover.rng
        pix = np.empty(states.size, dtype=np.int64)
        for q in np.unique(states):
            sel = np.flatnonzero(states == q)
            cand = pixels[int(q)]
            pix[sel] = cand[rng.integers(0, cand.size, size=sel.size)]
            near = self._focus.get(int(q))
            if near is not None:
                there = sel[rng.random(sel.size) < self._focus_share]
                pix[there] = near[rng.integers(0, near.size, size=there.size)]
        return states * self.tables.num_frontiers, self._points_in(pix)

    def _labels_at(self, pts: np.ndarray) -> np.ndarray:
        rows = self.map.labels.shape[0]
        col = np.minimum((pts[:, 0] * self._sx).astype(np.int64), self._cols - 1)
        row = np.minimum((pts[:, 1] * self._sy).astype(np.int64), rows - 1)
        return self._labels_flat[row * self._cols + col].astype(np.int64)

    # ----------------------------------------------------------------- step
    def _count_cycles(self, q: np.ndarray) -> np.ndarray:
        """Add the accepting sets that automaton states ``q`` [N] lie in to each rover's
        current cycle; a cycle is complete once every set was visited since the previous one
        (or since the start). Returns bool [N]: a cycle completed on this step."""
        mask = self._cycle_mask | self.tables.set_bits[q]
        done = (mask == self._all_sets) & (self._all_sets > 0)
        self.cycles += done
        self._cycle_mask = np.where(done, 0, mask)
        return done

    def step(self, action: np.ndarray, epsilon: np.ndarray | None = None) -> Step:
        """Advance every rover one product step (see the class docstring); no auto-reset."""
        t = self.tables
        n = self.num_envs
        heading = normalise_headings(action)
        if heading.shape[0] != n:
            raise ValueError(f"action must be [{n}, 2], got {list(np.shape(action))}")
        rv = self.rover
        new = move(
            self.positions, heading, rv.draw_distances(n), rv.width, rv.height, rv.draw_push(n)
        )
        label = self._labels_at(new)
        sym = label
        if epsilon is not None:
            e = np.asarray(epsilon, dtype=np.int64).reshape(n)
            jump = e > 0
            if jump.any():
                q = t.q_of_z[self._z]
                bad = jump & ((e > t.epsilon_counts[q]) | (e < 0))
                if bad.any() or (e < 0).any():
                    i = int(np.flatnonzero(bad | (e < 0))[0])
                    raise ValueError(
                        f"rover {i}: ε-choice {int(e[i])} at automaton state {int(q[i])}, which "
                        f"has {int(t.epsilon_counts[q[i]])} ε-edge(s)"
                    )
                new[jump] = self.positions[jump]
                label = np.where(jump, self._labels_at(new), label)
                sym = np.where(jump, t.num_classes - 1 + e, label)
        k = self._z * t.num_symbols + sym
        z = t.next_z[k]
        self._z = z
        self.positions = new
        self.steps += 1
        reset = t.reset[k]
        self.resets += reset
        cycle = self._count_cycles(t.q_of_z[z])
        terminated = t.sink_of_z[z]
        truncated = (self.steps >= self.max_steps) & ~terminated
        self.dwell = np.where(self.cycles >= self.config.success_cycles, self.dwell + 1, -1)
        held = (self.dwell >= self.config.success_dwell) | (truncated & (self.dwell >= 0))
        success = held & t.region_of_z[z]
        obs = np.empty((n, self.obs_dim), dtype=np.float32)
        obs[:, :2] = new * self._obs_scale - 1.0
        if self.obs_dim > 2:
            obs[:, 2:] = t.frontier_bits[z]
        q = t.q_of_z[z]
        info = {
            "q": q,
            "label": label,
            "reset": reset,
            "resets": self.resets.copy(),
            "cycle": cycle,
            "cycles": self.cycles.copy(),
            "frontier": t.frontier_masks[z % t.num_frontiers],
        }
        return Step(obs, q, self._reward[k], terminated, truncated, success, info)
