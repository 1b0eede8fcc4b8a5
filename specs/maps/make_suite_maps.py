"""Draw the eight maps of the benchmark suite (bench/suite.toml) with opencv.

Procedural like the shipped maps (``make_maps.py``, whose helpers this script imports), each
made to stress one thing: ``corridor`` (small, a goal behind a narrow passage), ``rooms``
(four rooms, walls with doorways, a fixed start), ``patrol`` (two targets on either side of an
unsafe lake), ``choice`` (a near target inside a breached crater against a far one on open
ground, D about the targets' size), ``large`` (600 × 450 km, eight targets hundreds of
rover-steps apart, unsafe blobs between them), ``outpost`` (a home region, two sites, a
crevasse, a fixed start), ``streaks`` (two targets thinner than a rover step, an unsafe
slope between them, a fixed start) and ``slopes`` (a sample site on a slope, whose pixels
carry two labels, and one off it). 1 px = 1 m (``large``: 1 px = 1 km). Run from anywhere:

    .venv/bin/python specs/maps/make_suite_maps.py

It writes ``NAME.png``/``NAME.toml`` next to this file for each map, deterministically (fixed
seed). Each legend's ``max_steps`` is sized from the map: about twice the rover-steps (mean step
D/2) of the map's hardest mission from its worst start, along the shortest safe path
(8-connected pixel moves times 4 ln(1 + √2)/π ≈ 1.12, the mean length of such a move over all
headings), plus the success dwell. At the end it loads each legend back with
``ltlsynth.env.maps.load_map`` and checks that every label reads back exactly as drawn.
"""

from __future__ import annotations

import itertools
import math
import sys
import textwrap
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import cv2
import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
from make_maps import (  # noqa: E402
    RED,
    RIM_COLOURS,
    T1_BLUE,
    T2_CYAN,
    fill,
    legend_entry,
    shade,
    terrain,
    write_png,
)

SEED = 20240601
TOLERANCE = 20
DWELL = 3 + 20  # K = 3 accepting cycles, then success_dwell = 20 steps (ltlsynth.env.config)
MOVE_LENGTH = 4 * math.log(1 + math.sqrt(2)) / math.pi  # mean Euclid / Chebyshev over headings

# Label colours (RGB): saturated, far from every terrain palette below.
GREEN = (0, 200, 60)
YELLOW = (240, 220, 0)
MAGENTA = (255, 0, 128)
PURPLE = (150, 0, 255)

Colour = tuple[int, int, int]


@dataclass
class Drawn:
    """One drawn map: the image, its label masks in legend order, and what its legend says."""

    name: str
    title: str
    notes: list[str]
    image: np.ndarray
    labels: dict[str, tuple[np.ndarray, Colour]]
    unsafe: str
    unit: str
    step: float
    tour: list[str]
    tour_note: str
    start: tuple[float, float] | None = None  # a fixed start (pixel centre), else random-safe
    start_note: str = ""
    checks: list[str] = field(default_factory=list)
    carries: dict[str, tuple[str, ...]] = field(default_factory=dict)
    """A painted region whose pixels carry several propositions (its colour is listed under
    each, docs/maps.md): region -> those propositions. Any other region is its proposition."""

    @property
    def shape(self) -> tuple[int, int]:
        """(height, width) in pixels."""
        return self.image.shape[:2]

    def props(self, region: str) -> tuple[str, ...]:
        """The propositions the pixels of a painted region carry."""
        return self.carries.get(region, (region,))

    @property
    def propositions(self) -> list[str]:
        """The legend's propositions, in order of first appearance over the regions."""
        return list(dict.fromkeys(p for region in self.labels for p in self.props(region)))

    def mask(self, name: str) -> np.ndarray:
        """The pixels of a region of ``carries``, or of every region carrying proposition
        ``name``."""
        if name in self.carries:
            return self.labels[name][0]
        regions = [m for region, (m, _) in self.labels.items() if name in self.props(region)]
        return np.logical_or.reduce(regions)


# --------------------------------------------------------------------------- drawing helpers
def disc(shape: tuple[int, int], centre: tuple[float, float], r: int) -> np.ndarray:
    """A filled circle (no anti-aliasing) as a boolean mask."""
    m = np.zeros(shape, np.uint8)
    cv2.circle(m, (round(centre[0]), round(centre[1])), r, 255, -1, lineType=cv2.LINE_8)
    return m > 0


def blob(
    rng: np.random.Generator,
    centre: tuple[float, float],
    r: float,
    aspect: float = 1.0,
    angle: float = 0.0,
    wobble: float = 0.25,
) -> np.ndarray:
    """Vertices of an irregular closed outline around ``centre`` (smoothed random radii)."""
    n = 48
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    noise = np.convolve(np.tile(rng.standard_normal(n), 3), np.ones(7) / 7, mode="same")[n:-n]
    rad = r * (1 + wobble * noise / (np.abs(noise).max() + 1e-9))
    x, y = rad * np.cos(t) * aspect, rad * np.sin(t)
    ca, sa = math.cos(angle), math.sin(angle)
    return np.stack([centre[0] + ca * x - sa * y, centre[1] + sa * x + ca * y], 1)


def polygon_mask(shape: tuple[int, int], pts: np.ndarray) -> np.ndarray:
    """A filled polygon as a boolean mask."""
    m = np.zeros(shape, np.uint8)
    fill(m, pts)
    return m > 0


def paint(
    img: np.ndarray, labels: dict[str, tuple[np.ndarray, Colour]]
) -> dict[str, tuple[np.ndarray, Colour]]:
    """Make the masks exclusive (an earlier label wins a pixel) and paint each in its colour."""
    taken = np.zeros(img.shape[:2], bool)
    out: dict[str, tuple[np.ndarray, Colour]] = {}
    for name, (m, c) in labels.items():
        m = m & ~taken
        taken |= m
        img[m] = c
        out[name] = (m, c)
    return out


# --------------------------------------------------------------------------- distances
def geodesic(free: np.ndarray, source: np.ndarray, until: np.ndarray | None = None) -> np.ndarray:
    """Fewest 8-connected pixel moves from ``source`` to every pixel through ``free`` ones
    (-1: unreachable); with ``until``, stop as soon as a pixel of it is reached."""
    dist = np.full(free.shape, -1, np.int32)
    free8 = free.astype(np.uint8)
    reached = (source & free).astype(np.uint8)
    frontier = reached.copy()
    dist[reached > 0] = 0
    kernel = np.ones((3, 3), np.uint8)
    k = 0
    while frontier.any():
        if until is not None and (dist[until] >= 0).any():
            break
        new = cv2.dilate(frontier, kernel) & free8 & (1 - reached)
        k += 1
        dist[new > 0] = k
        reached |= new
        frontier = new
    return dist


def tour_moves(m: Drawn) -> tuple[int, list[int]]:
    """Pixel moves of the map's hardest mission: from the start (the worst random-safe start) to
    the first visit, then between consecutive visits; checks every safe pixel can reach it."""
    free = ~m.mask(m.unsafe)
    first = m.mask(m.tour[0])
    dist = geodesic(free, first)
    if (dist[free] < 0).any():
        ys, xs = np.nonzero(free & (dist < 0))
        raise SystemExit(f"{m.name}: safe pixel ({xs[0]}, {ys[0]}) cannot reach {m.tour[0]}")
    if m.start is None:
        legs = [int(dist[free].max())]
    else:
        legs = [int(dist[int(m.start[1]), int(m.start[0])])]
    for a, b in itertools.pairwise(m.tour):
        d = geodesic(free, m.mask(a), until=m.mask(b))[m.mask(b)]
        if (d < 0).all():
            raise SystemExit(f"{m.name}: {b} cannot be reached from {a}")
        legs.append(int(d[d >= 0].min()))
    return sum(legs), legs


def size_max_steps(m: Drawn) -> tuple[int, float]:
    """``max_steps``: 2 × (rover-steps of the hardest mission at the mean step D/2 + dwell),
    rounded up to 50; also returns the rover-step estimate."""
    moves, _ = tour_moves(m)
    length = moves * MOVE_LENGTH  # 1 px = 1 unit on every suite map
    steps = length / (m.step / 2)
    return 50 * math.ceil(2 * (steps + DWELL) / 50), steps


# --------------------------------------------------------------------------- corridor
def make_corridor(rng: np.random.Generator) -> Drawn:
    """200 × 150 m: a wall of two unsafe bands split by a 10 m passage; the goal behind it in
    the east; a and b at the passage's west and east mouths."""
    h, w = 150, 200
    e = terrain(rng, h, w)
    img = shade(e, (125, 118, 108), (185, 176, 160))
    ys = np.arange(h, dtype=np.float64)
    x0 = 116 + 3 * np.sin(ys / 11.0) + 2 * np.sin(ys / 5.0 + 1.0)
    wall = polygon_mask(
        (h, w), np.concatenate([np.stack([x0, ys], 1), np.stack([x0[::-1] + 18, ys[::-1]], 1)])
    )
    wall[70:80, :] = False  # the passage: 10 m = 2 D wide, 18 m long
    goal = disc((h, w), (180, 125), 7)
    a = disc((h, w), (92, 75), 6)
    b = disc((h, w), (154, 75), 6)
    labels = paint(
        img,
        {"goal": (goal, GREEN), "obstacle": (wall, RED), "a": (a, T1_BLUE), "b": (b, YELLOW)},
    )
    m = Drawn(
        name="corridor",
        title="Corridor: a goal behind a narrow passage",
        notes=[
            "Red: two unsafe bands (obstacle) that split the map west/east, leaving one passage",
            "10 m (2 D) wide and 18 m long. Green: the goal, in the east. Blue a / yellow b: at",
            "the passage's west / east mouths (b lies on the straight line from the east to a).",
            "200 x 150 m, 1 px = 1 m, D = 5 m: small. Missions: reach_avoid, ordered.",
        ],
        image=img,
        labels=labels,
        unsafe="obstacle",
        unit="m",
        step=5.0,
        tour=["goal"],
        tour_note="reach-avoid mission (F goal & G !obstacle)",
        start_note="anywhere safe",
    )
    sealed = ~wall.copy()
    sealed[70:80, 100:150] = False
    if (geodesic(sealed, a, until=goal)[goal] >= 0).any():
        raise SystemExit("corridor: the goal is reachable without the passage")
    return m


# --------------------------------------------------------------------------- rooms
ROOMS_HOME = (100.5, 60.5)


def make_rooms(rng: np.random.Generator) -> Drawn:
    """320 × 240 m: four rooms in a ring, walls (unsafe) with 16 m doorways, a pillar in two
    rooms across the straight way, one target per room, home in the first, a fixed start."""
    h, w = 240, 320
    e = terrain(rng, h, w, levels=6)
    img = shade(e, (140, 138, 132), (192, 190, 182))
    u = np.zeros((h, w), bool)
    u[:6, :] = u[-6:, :] = u[:, :6] = u[:, -6:] = True  # outer walls
    u[:, 156:164] = True
    u[116:124, :] = True
    u[36:52, 156:164] = False  # doorway TL - TR
    u[186:202, 156:164] = False  # doorway BL - BR
    u[116:124, 56:72] = False  # doorway TL - BL
    u[116:124, 250:266] = False  # doorway TR - BR
    u[14:71, 214:234] = True  # pillar in TR, between its door and t2
    u[150:216, 84:104] = True  # pillar in BL, between its door and t4
    home = np.zeros((h, w), bool)
    home[51:70, 88:113] = True
    labels = paint(
        img,
        {
            "t1": (disc((h, w), (30, 30), 8), T1_BLUE),
            "t2": (disc((h, w), (294, 26), 8), T2_CYAN),
            "t3": (disc((h, w), (292, 212), 8), PURPLE),
            "t4": (disc((h, w), (30, 212), 8), YELLOW),
            "home": (home, MAGENTA),
            "u": (u, RED),
        },
    )
    return Drawn(
        name="rooms",
        title="Rooms: four rooms, walls with doorways",
        notes=[
            "Red: walls (u), 8 m thick, outer walls included; 16 m (4 D) doorways link the rooms",
            "in a ring TL - TR - BR - BL - TL; a pillar in TR and BL lies across the straight",
            "way from the door to the target. t1 (blue) TL, t2 (cyan) TR, t3 (purple) BR,",
            "t4 (yellow) BL; home (magenta) in TL, where the rover starts.",
            "320 x 240 m, 1 px = 1 m, D = 4 m. Missions: seq4, melas_form, tour.",
        ],
        image=img,
        labels=labels,
        unsafe="u",
        unit="m",
        step=4.0,
        tour=["t1", "t2", "t3", "t4", "home"],
        tour_note="tour mission (t1, t2, t3, t4, then home)",
        start=ROOMS_HOME,
        start_note="the rover starts at home's centre",
    )


# --------------------------------------------------------------------------- patrol
def make_patrol(rng: np.random.Generator) -> Drawn:
    """400 × 300 m: a and b 310 m apart, west and east of an unsafe lake that leaves a strip of
    about 40 m along the north and south edges."""
    h, w = 300, 400
    e = terrain(rng, h, w)
    img = shade(e, (170, 150, 115), (222, 202, 162))
    lake = polygon_mask((h, w), blob(rng, (200, 150), 110, aspect=0.85, wobble=0.08))
    shore = cv2.dilate(lake.astype(np.uint8), np.ones((7, 7), np.uint8)) > 0
    img[shore] = shade(e, (130, 118, 95), (170, 155, 125))[shore]
    labels = paint(
        img,
        {
            "a": (disc((h, w), (45, 150), 10), T1_BLUE),
            "b": (disc((h, w), (355, 150), 10), YELLOW),
            "u": (lake, RED),
        },
    )
    return Drawn(
        name="patrol",
        title="Patrol: two targets across an unsafe lake",
        notes=[
            "Red: a lake (u) in the middle, leaving strips along the north and south edges.",
            "Blue a (west) and yellow b (east), 310 m apart: every round trip goes around it.",
            "400 x 300 m, 1 px = 1 m, D = 8 m. Mission: surveillance.",
        ],
        image=img,
        labels=labels,
        unsafe="u",
        unit="m",
        step=8.0,
        tour=["a", "b", "a", "b", "a"],
        tour_note="surveillance mission (three full a-b cycles: a, b, a, b, a)",
        start_note="anywhere safe",
    )


# --------------------------------------------------------------------------- choice
def make_choice(rng: np.random.Generator) -> Drawn:
    """300 × 200 m: a crater (unsafe rim) with a 12 m breach facing east holds a near target a;
    a far target b lies on open ground; the targets are about D across."""
    h, w = 200, 300
    e = terrain(rng, h, w)
    img = shade(e, (150, 108, 82), (205, 162, 126))
    outer = polygon_mask((h, w), blob(rng, (100, 100), 52, wobble=0.08))
    inner = polygon_mask((h, w), blob(rng, (100, 100), 26, wobble=0.08))
    rim = outer & ~inner
    rim[94:106, 100:] = False  # the breach: 12 m = 1.5 D wide, through a rim ~26 m thick
    labels = paint(
        img,
        {
            "a": (disc((h, w), (100, 100), 5), T1_BLUE),
            "b": (disc((h, w), (278, 178), 5), YELLOW),
            "u": (rim, RED),
        },
    )
    return Drawn(
        name="choice",
        title="Choice: a near target through a narrow breach, a far one on open ground",
        notes=[
            "Red: a crater rim (u) with one breach 12 m (1.5 D) wide facing east. Blue a: in the",
            "crater, near the map's centre but only through the breach (risky). Yellow b: far in",
            "the south-east corner, on open ground (safe). Both are 11 m across, about D.",
            "300 x 200 m, 1 px = 1 m, D = 8 m. Mission: choice.",
        ],
        image=img,
        labels=labels,
        unsafe="u",
        unit="m",
        step=8.0,
        tour=["b"],
        tour_note="choice mission taking the safe target b",
        start_note="anywhere safe",
    )


# --------------------------------------------------------------------------- large
LARGE_BASE = [(80, 110), (230, 110), (380, 110), (530, 110)]
LARGE_BASE += [(530, 340), (380, 340), (230, 340), (80, 340)]


def make_large(rng: np.random.Generator) -> Drawn:
    """600 × 450 km: eight targets t1..t8 in a snake, an unsafe blob across the straight way of
    every leg and more blobs scattered; enclosed pockets are filled in as unsafe."""
    h, w = 450, 600
    e = terrain(rng, h, w)
    img = shade(e, (140, 110, 85), (200, 170, 135))
    centres = [(x + rng.uniform(-20, 20), y + rng.uniform(-20, 20)) for x, y in LARGE_BASE]
    targets = [disc((h, w), c, 6) for c in centres]
    keep_out = cv2.dilate(
        np.any(targets, axis=0).astype(np.uint8), np.ones((25, 25), np.uint8)
    ).astype(bool)
    u = np.zeros((h, w), bool)
    for (x0, y0), (x1, y1) in itertools.pairwise(centres):
        ang = math.atan2(y1 - y0, x1 - x0)
        off = rng.uniform(-8, 8)
        mid = ((x0 + x1) / 2 - off * math.sin(ang), (y0 + y1) / 2 + off * math.cos(ang))
        pts = blob(rng, mid, rng.uniform(24, 32), aspect=0.6, angle=ang)
        u |= polygon_mask((h, w), pts) & ~keep_out
    placed = 0
    while placed < 14:
        c = (rng.uniform(20, w - 20), rng.uniform(20, h - 20))
        m = polygon_mask((h, w), blob(rng, c, rng.uniform(10, 24), rng.uniform(0.6, 1.4)))
        if (m & keep_out).any():
            continue
        u |= m
        placed += 1
    _, comp = cv2.connectedComponents((~u).astype(np.uint8), connectivity=8)
    main = comp[int(centres[0][1]), int(centres[0][0])]
    u |= comp != main  # pockets the rover could land in but never leave
    labels = paint(
        img,
        {
            **{f"t{k + 1}": (t, RIM_COLOURS[k]) for k, t in enumerate(targets)},
            "u": (u, RED),
        },
    )
    return Drawn(
        name="large",
        title="Large: eight targets far apart, unsafe blobs between them",
        notes=[
            "Red: unsafe blobs (u), one across the straight way of each leg t_k -> t_k+1 and 14",
            "more scattered. t1..t8 (12 km across, colours as Victoria's t1..t8) in a snake:",
            "t1..t4 west to east in the north, t5..t8 east to west in the south.",
            "600 x 450 km, 1 px = 1 km, D = 3 km: legs of ~100 rover-steps. Missions: seq2, seq8.",
        ],
        image=img,
        labels=labels,
        unsafe="u",
        unit="km",
        step=3.0,
        tour=[f"t{k}" for k in range(1, 9)],
        tour_note="seq8 mission (t1 .. t8)",
        start_note="anywhere safe",
    )


# --------------------------------------------------------------------------- outpost
OUTPOST_START = (24.5, 24.5)


def make_outpost(rng: np.random.Generator) -> Drawn:
    """240 × 180 m: home (the outpost) in the south-east, site a among rocks in the south-west,
    site b in the north-east beyond a crevasse from the north edge; a fixed start north-west."""
    h, w = 180, 240
    e = terrain(rng, h, w)
    img = shade(e, (110, 115, 115), (172, 174, 166))
    ys = np.arange(0, 116, dtype=np.float64)
    x0 = 113 + 4 * np.sin(ys / 13.0) + 2 * np.sin(ys / 4.0)
    u = polygon_mask(
        (h, w), np.concatenate([np.stack([x0, ys], 1), np.stack([x0[::-1] + 14, ys[::-1]], 1)])
    )
    for deg in (20, 110, 200, 290):
        t = math.radians(deg)
        u |= polygon_mask((h, w), blob(rng, (60 + 25 * math.cos(t), 140 + 25 * math.sin(t)), 9))
    home = np.zeros((h, w), bool)
    home[126:156, 186:222] = True
    labels = paint(
        img,
        {
            "home": (home, MAGENTA),
            "a": (disc((h, w), (60, 140), 10), T1_BLUE),
            "b": (disc((h, w), (200, 40), 10), YELLOW),
            "u": (u, RED),
        },
    )
    return Drawn(
        name="outpost",
        title="Outpost: a home region and two sites",
        notes=[
            "Magenta: home, 36 x 30 m in the south-east. Blue a: a site 20 m across among four",
            "rocks (u) in the south-west, near the start. Yellow b: a site in the north-east,",
            "beyond a crevasse (u) that runs from the north edge two thirds of the way down.",
            "240 x 180 m, 1 px = 1 m, D = 4 m. Missions: stay (F G home), settle.",
        ],
        image=img,
        labels=labels,
        unsafe="u",
        unit="m",
        step=4.0,
        tour=["b"],
        tour_note="settle mission at the far site b (home is nearer)",
        start=OUTPOST_START,
        start_note="the rover starts at the north-west lander",
    )


# --------------------------------------------------------------------------- streaks
STREAKS_START = (30.5, 140.5)


def streak(
    shape: tuple[int, int], a: tuple[float, float], b: tuple[float, float], width: float
) -> np.ndarray:
    """A straight streak from a to b, ``width`` across, as a boolean mask."""
    (x0, y0), (x1, y1) = a, b
    length = math.hypot(x1 - x0, y1 - y0)
    nx, ny = -(y1 - y0) / length * width / 2, (x1 - x0) / length * width / 2
    pts = np.array([[x0 + nx, y0 + ny], [x1 + nx, y1 + ny], [x1 - nx, y1 - ny], [x0 - nx, y0 - ny]])
    return polygon_mask(shape, pts)


def make_streaks(rng: np.random.Generator) -> Drawn:
    """240 × 170 m, D = 10 m: two targets thinner than a rover step (tilted streaks 6 and 7 m
    across), an unsafe slope between them, a fixed start in the south-west."""
    h, w = 170, 240
    e = terrain(rng, h, w)
    img = shade(e, (120, 100, 80), (190, 165, 135))
    u = polygon_mask((h, w), np.array([[95, 0], [117, 0], [150, 100], [128, 100]]))
    u |= polygon_mask((h, w), blob(rng, (120, 140), 13, aspect=1.4))
    u |= polygon_mask((h, w), blob(rng, (200, 125), 9))
    t1 = streak((h, w), (185, 25), (205, 90), 6.0)
    t2 = streak((h, w), (30, 20), (55, 95), 7.0)
    labels = paint(img, {"t1": (t1, T1_BLUE), "t2": (t2, T2_CYAN), "u": (u, RED)})
    return Drawn(
        name="streaks",
        title="Streaks: targets thinner than a rover step",
        notes=[
            "Blue t1: a tilted streak 6 m across and 68 m long in the east. Cyan t2: one 7 m",
            "across and 79 m long in the north-west. Red u: a slope from the north edge down the",
            "middle, a rock across the straight way from the start to t1, one more east of it.",
            "240 x 170 m, 1 px = 1 m, D = 10 m: a step is longer than the targets are wide, and",
            "the Melas form must stay in t2. Mission: melas_form.",
        ],
        image=img,
        labels=labels,
        unsafe="u",
        unit="m",
        step=10.0,
        tour=["t1", "t2"],
        tour_note="Melas form (t1, then t2)",
        start=STREAKS_START,
        start_note="the rover starts in the south-west",
    )


# --------------------------------------------------------------------------- slopes
def make_slopes(rng: np.random.Generator) -> Drawn:
    """300 × 200 m: a slope band from the north-west to the south-east, one sample site on
    it (pixels that are both s and slope: one colour listed under both), one off it, and an
    unsafe crater on the slope between them."""
    h, w = 200, 300
    e = terrain(rng, h, w)
    img = shade(e, (150, 135, 120), (205, 190, 170))
    band = polygon_mask((h, w), np.array([[0, 20], [0, 90], [300, 190], [300, 120]]))
    on = disc((h, w), (70, 80), 9)  # the site on the slope
    crater = polygon_mask((h, w), blob(rng, (170, 120), 22, aspect=1.3))
    rocks = polygon_mask((h, w), blob(rng, (60, 165), 14))
    labels = paint(
        img,
        {
            "u": (crater | rocks, RED),
            "slope_site": (on, PURPLE),
            "flat_site": (disc((h, w), (245, 45), 9), YELLOW),
            "slope": (band, GREEN),
        },
    )
    return Drawn(
        name="slopes",
        title="Slopes: a sample site on a slope and one off it",
        notes=[
            "Green: a slope band from the north-west to the south-east. Purple: a sample site on",
            "the slope in the west (s and slope: its colour is listed under both). Yellow s: a",
            "site off the slope in the north-east. Red u: a crater on the band between them,",
            "rocks in the south-west. 300 x 200 m, 1 px = 1 m, D = 4 m. Mission: sample.",
        ],
        image=img,
        labels=labels,
        unsafe="u",
        unit="m",
        step=4.0,
        tour=["flat_site", "slope_site"],
        tour_note="sample mission (the site off the slope, then the one on it)",
        start_note="anywhere safe",
        carries={"slope_site": ("s", "slope"), "flat_site": ("s",)},
    )


MAKERS: list[Callable[[np.random.Generator], Drawn]] = [
    make_corridor,
    make_rooms,
    make_patrol,
    make_choice,
    make_large,
    make_outpost,
    make_streaks,
    make_slopes,
]


# --------------------------------------------------------------------------- legend
def legend(m: Drawn, max_steps: int, steps: float) -> str:
    """The legend TOML: a comment header describing the map, then its keys."""
    h, w = m.shape
    step = f"step_length = {m.step:.1f}"
    text = [
        f"{m.title}. Drawn by specs/maps/make_suite_maps.py (procedural, seed {SEED}).",
        *m.notes,
        f"max_steps: 2 x (rover-steps of the hardest mission + {DWELL} for the success dwell), "
        f"rounded up to 50; hardest: the {m.tour_note}, ~{steps:.0f} rover-steps from the worst "
        "start along the shortest safe path at the mean step D/2.",
    ]
    lines = [f"# {ln}" for para in text for ln in textwrap.wrap(para, 92)]
    lines += [
        f'image = "{m.name}.png"',
        f'unit = "{m.unit}"',
        f"width = {w:.1f}",
        f"height = {h:.1f}",
        f"{step:<24}# D: each move covers a distance drawn uniformly from (0, D]",
        f"max_steps = {max_steps}",
        "",
        "[start]",
    ]
    kind = 'kind = "random-safe"' if m.start is None else 'kind = "point"'
    lines.append(f"{kind:<24}# {m.start_note}")
    if m.start is not None:
        lines.append(f"at = [{m.start[0]:.1f}, {m.start[1]:.1f}]")
    lines += ["", "[labels]"]
    for name in m.propositions:  # the colour of the proposition alone first
        regions = sorted(m.labels, key=lambda region: len(m.props(region)))
        colours = [m.labels[region][1] for region in regions if name in m.props(region)]
        if len(colours) == 1:
            lines.append(legend_entry(name, colours[0], TOLERANCE))
        else:
            listed = ", ".join('"#{:02x}{:02x}{:02x}"'.format(*c) for c in colours)
            lines.append(f"{name} = {{ colours = [{listed}], tolerance = {TOLERANCE} }}")
    return "\n".join(lines) + "\n"


def main() -> int:
    """Draw the eight maps, write PNG + TOML, and verify the labels read back exactly."""
    sys.path.insert(0, str(HERE.parents[1]))
    from ltlsynth.env.maps import load_map

    rng = np.random.default_rng(SEED)
    drawn = [make(rng) for make in MAKERS]
    for m in drawn:
        max_steps, steps = size_max_steps(m)
        write_png(HERE / f"{m.name}.png", m.image)
        (HERE / f"{m.name}.toml").write_text(legend(m, max_steps, steps))
        lm = load_map(HERE / f"{m.name}.toml")
        if list(lm.propositions) != m.propositions:
            raise SystemExit(f"{m.name}: legend binds {lm.propositions}, drew {m.propositions}")
        for prop in lm.propositions:
            carrying = [k for k, c in enumerate(lm.classes) if prop in c]
            if not np.array_equal(np.isin(lm.labels, carrying), m.mask(prop)):
                raise SystemExit(f"{m.name}: label {prop} does not read back as drawn")
        counts = ", ".join(f"{p or 'none'}={c}" for p, c in lm.pixel_counts().items())
        size = (HERE / f"{m.name}.png").stat().st_size
        print(
            f"{m.name}: {lm.shape[1]}x{lm.shape[0]} px, {size / 1024:.0f} KiB, D = {m.step:g} "
            f"{m.unit}, max_steps {max_steps} (~{steps:.0f} steps), {counts}"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
