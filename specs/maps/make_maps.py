"""Draw the two shipped maps (Melas-Chasma-like canyon, Victoria-crater-like rim) with opencv.

The paper's NASA images are not ours to ship, so these are procedural stand-ins with the
same physical sizes and the same kind of structure. Run from anywhere:

    .venv/bin/python specs/maps/make_maps.py

It writes ``melas.png``/``melas.toml`` and ``victoria.png``/``victoria.toml`` next to this
file, deterministically (fixed seed), and then loads each legend back to check that every
pixel's label is exactly the region that was drawn.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import cv2
import numpy as np

HERE = Path(__file__).resolve().parent
SEED = 20190401

# Label colours (RGB): saturated, far from the desaturated terrain palette.
RED = (214, 40, 40)
T1_BLUE = (30, 70, 235)
T2_CYAN = (0, 190, 235)
RIM_COLOURS = [
    (255, 0, 128),
    (255, 110, 0),
    (240, 220, 0),
    (120, 230, 0),
    (0, 200, 60),
    (0, 220, 200),
    (0, 150, 255),
    (40, 40, 255),
    (150, 0, 255),
    (240, 0, 240),
    (255, 160, 210),
    (0, 255, 140),
]


def terrain(rng: np.random.Generator, h: int, w: int, levels: int = 10) -> np.ndarray:
    """Smooth value noise in [0, 1), quantised to a few levels so the PNG stays small."""
    acc = np.zeros((h, w), np.float32)
    for cells, weight in ((6, 0.55), (14, 0.3), (40, 0.15)):
        grid = rng.random((cells, max(2, cells * w // h))).astype(np.float32)
        acc += weight * cv2.resize(grid, (w, h), interpolation=cv2.INTER_CUBIC)
    acc = (acc - acc.min()) / (acc.max() - acc.min() + 1e-9)
    return np.floor(acc * levels) / levels


def shade(e: np.ndarray, low: tuple[int, int, int], high: tuple[int, int, int]) -> np.ndarray:
    """RGB terrain by blending two desaturated colours with the elevation field."""
    lo, hi = np.array(low, np.float32), np.array(high, np.float32)
    return (lo + (hi - lo) * e[..., None]).astype(np.uint8)


def write_png(path: Path, rgb: np.ndarray) -> None:
    """Save an RGB image as a maximally compressed PNG."""
    ok = cv2.imwrite(str(path), rgb[:, :, ::-1], [cv2.IMWRITE_PNG_COMPRESSION, 9])
    if not ok:
        raise SystemExit(f"cannot write {path}")


def legend_entry(name: str, colour: tuple[int, int, int], tol: int) -> str:
    """One line of the [labels] table."""
    hexcode = "#{:02x}{:02x}{:02x}".format(*colour)
    return f'{name} = {{ colour = "{hexcode}", tolerance = {tol} }}'


def fill(mask: np.ndarray, pts: np.ndarray) -> None:
    """Fill a polygon (x, y pixel vertices) into a uint8 mask, without anti-aliasing."""
    cv2.fillPoly(mask, [np.round(pts).astype(np.int32)], 255, lineType=cv2.LINE_8)


# --------------------------------------------------------------------------- Melas
MELAS_W, MELAS_H = 457, 323  # pixels: 1 px ≈ 1 km (456.98 × 322.58 km)
MELAS_LANDINGS = [(2, 2), (14, 165), (113, 199), (122, 113)]  # the paper's Fig. 5 starts (km)


def make_melas(rng: np.random.Generator) -> dict[str, np.ndarray]:
    """A west-east canyon: plateau, darker floor, red unsafe slopes on the walls of the western
    half with a landslide lobe, low-risk targets t1 on the east floor and t2 near the slopes."""
    h, w = MELAS_H, MELAS_W
    xs = np.arange(w, dtype=np.float64)
    centre = 170 + 35 * np.sin(xs / 75.0) + 10 * np.sin(xs / 23.0 + 1.0)
    half = 48 + 10 * np.sin(xs / 41.0 + 0.5)
    top, bottom = centre - half, centre + half
    floor = np.zeros((h, w), np.uint8)
    fill(floor, np.concatenate([np.stack([xs, top], 1), np.stack([xs[::-1], bottom[::-1]], 1)]))
    e = terrain(rng, h, w)
    img = shade(e, (150, 120, 95), (205, 180, 150))
    img[floor > 0] = shade(e, (95, 80, 70), (140, 120, 100))[floor > 0]

    unsafe = np.zeros((h, w), np.uint8)
    band = 16 + 6 * np.sin(xs / 13.0)
    seg = (xs >= 40) & (xs <= 320)
    for edge, sign in ((top, 1), (bottom, -1)):
        inner = edge + sign * band
        pts = np.concatenate(
            [np.stack([xs[seg], edge[seg]], 1), np.stack([xs[seg][::-1], inner[seg][::-1]], 1)]
        )
        fill(unsafe, pts)
    # a landslide lobe reaching into the floor from the north wall, and a mesa on the floor
    lobe_x = 200
    ang = np.linspace(0, 2 * np.pi, 40, endpoint=False)
    r = 22 + 4 * rng.random(40)
    fill(unsafe, np.stack([lobe_x + r * np.cos(ang), top[lobe_x] + 20 + 1.3 * r * np.sin(ang)], 1))
    r = 10 + 3 * rng.random(40)
    fill(unsafe, np.stack([260 + 1.6 * r * np.cos(ang), centre[260] + 14 + r * np.sin(ang)], 1))

    t1 = np.zeros((h, w), np.uint8)
    for cx, dy in ((352, -18), (366, 6), (381, -9), (394, 16), (407, -3), (372, 26)):
        cv2.circle(t1, (cx, round(centre[cx] + dy)), 3, 255, -1, lineType=cv2.LINE_8)
    t2 = np.zeros((h, w), np.uint8)
    for cx, side in ((62, -1), (84, 1), (101, -1), (123, 1), (146, -1)):
        edge = top[cx] + band[cx] if side < 0 else bottom[cx] - band[cx]
        cy = round(edge - side * 11)
        cv2.circle(t2, (cx, cy), 4, 255, -1, lineType=cv2.LINE_8)
    unsafe[(t1 > 0) | (t2 > 0)] = 0
    for x, y in MELAS_LANDINGS:
        if unsafe[y, x] or t1[y, x] or t2[y, x]:
            raise SystemExit(f"Melas landing point ({x}, {y}) km is not plain safe ground")
    img[unsafe > 0] = RED
    img[t1 > 0] = T1_BLUE
    img[t2 > 0] = T2_CYAN
    return {"image": img, "u": unsafe > 0, "t1": t1 > 0, "t2": t2 > 0}


MELAS_TOML = """\
# Melas-Chasma-like canyon, drawn by specs/maps/make_maps.py (procedural, seed {seed}).
# Red: unsafe slopes (u). Blue: low-risk targets on the east floor (t1).
# Cyan: riskier targets near the western slopes (t2). 1 px ≈ 1 km.
image = "melas.png"
unit = "km"
width = 456.98
height = 322.58
step_length = 2.0       # D: each move covers a distance drawn uniformly from (0, D]
max_steps = 1000

[start]
kind = "random-safe"    # the landing point is not known precisely (paper, section 4)

[labels]
{labels}
"""


# --------------------------------------------------------------------------- Victoria
VIC_W, VIC_H = 747, 530  # pixels: 1 px ≈ 1 m (746.98 × 530.12 m)
VIC_BAY = 7  # Bottomless Bay lies between t7 and t8


def make_victoria(rng: np.random.Generator) -> dict[str, np.ndarray]:
    """A scalloped crater (interior unsafe), twelve rim checkpoints from bottom-left to top-right,
    and a deep inlet between t7 and t8 that the straight t7→t8 line crosses."""
    h, w = VIC_H, VIC_W
    cx, cy, rx, ry = 374.0, 272.0, 262.0, 190.0
    phi = np.linspace(0, 2 * np.pi, 720, endpoint=False)
    wob = 1 + 0.035 * np.sin(9 * phi + 0.7) + 0.02 * np.sin(23 * phi + 2.0)
    wob += 0.01 * np.convolve(rng.standard_normal(720), np.ones(15) / 15, mode="same")
    angles = np.radians(
        135 + np.arange(12) * (180 / 11)
    )  # image angles, y down: 135° = bottom-left
    bay_at = (angles[VIC_BAY - 1] + angles[VIC_BAY]) / 2
    gap = np.angle(np.exp(1j * (phi - bay_at)))
    bay = 0.42 * np.exp(-((gap / 0.06) ** 2))  # a narrow, deep inlet pointing outwards
    radius = wob + bay
    rim = np.stack([cx + rx * radius * np.cos(phi), cy + ry * radius * np.sin(phi)], 1)
    unsafe = np.zeros((h, w), np.uint8)
    fill(unsafe, rim)

    e = terrain(rng, h, w)
    img = shade(e, (160, 130, 100), (215, 190, 160))
    dark = cv2.dilate(unsafe, np.ones((9, 9), np.uint8)) > 0
    img[dark] = shade(e, (110, 90, 75), (150, 125, 100))[dark]

    checkpoints = []
    for k, a in enumerate(angles):
        base = np.interp(a % (2 * np.pi), phi, wob, period=2 * np.pi)
        ex, ey = cx + rx * base * np.cos(a), cy + ry * base * np.sin(a)
        nx_, ny_ = np.cos(a) / rx, np.sin(a) / ry
        norm = math.hypot(nx_, ny_)
        px, py = ex + 30 * nx_ / norm, ey + 30 * ny_ / norm
        m = np.zeros((h, w), np.uint8)
        cv2.circle(m, (round(px), round(py)), 12, 255, -1, lineType=cv2.LINE_8)
        if (m & unsafe).any():
            raise SystemExit(f"checkpoint t{k + 1} overlaps the crater")
        checkpoints.append(((px, py), m > 0))
    for k in range(11):
        (x0, y0), (x1, y1) = checkpoints[k][0], checkpoints[k + 1][0]
        line = np.zeros((h, w), np.uint8)
        cv2.line(line, (round(x0), round(y0)), (round(x1), round(y1)), 255, 1)
        crosses = bool((line & unsafe).any())
        if crosses != (k + 1 == VIC_BAY):
            raise SystemExit(f"straight line t{k + 1} -> t{k + 2}: crosses crater = {crosses}")
    img[unsafe > 0] = RED
    out: dict[str, np.ndarray] = {"u": unsafe > 0}
    for k, (_, m) in enumerate(checkpoints):
        img[m] = RIM_COLOURS[k]
        out[f"t{k + 1}"] = m
    out["image"] = img
    out["start"] = np.array(checkpoints[0][0])
    return out


VICTORIA_TOML = """\
# Victoria-crater-like rim, drawn by specs/maps/make_maps.py (procedural, seed {seed}).
# Red: the crater interior (u). t1..t12: rim checkpoints from the bottom left, up the west
# side, to the top right; an inlet like "Bottomless Bay" cuts the rim between t7 and t8.
# 1 px ≈ 1 m.
image = "victoria.png"
unit = "m"
width = 746.98
height = 530.12
step_length = 10.0      # D: each move covers a distance drawn uniformly from (0, D]
max_steps = 800

[start]
kind = "point"          # the rover has landed: a fixed start at t1's centre
at = [{sx:.2f}, {sy:.2f}]

[labels]
{labels}
"""


def main() -> int:
    """Draw both maps, write PNG + TOML, and verify the labels read back exactly."""
    sys.path.insert(0, str(HERE.parents[1]))
    from ltlsynth.env.maps import load_map

    rng = np.random.default_rng(SEED)
    melas = make_melas(rng)
    write_png(HERE / "melas.png", melas["image"])
    labels = "\n".join(
        [
            legend_entry("t1", T1_BLUE, 20),
            legend_entry("t2", T2_CYAN, 20),
            legend_entry("u", RED, 20),
        ]
    )
    (HERE / "melas.toml").write_text(MELAS_TOML.format(seed=SEED, labels=labels))

    vic = make_victoria(rng)
    write_png(HERE / "victoria.png", vic["image"])
    entries = [legend_entry(f"t{k + 1}", c, 12) for k, c in enumerate(RIM_COLOURS)]
    entries.append(legend_entry("u", RED, 12))
    sx = vic["start"][0] * 746.98 / VIC_W
    sy = vic["start"][1] * 530.12 / VIC_H
    (HERE / "victoria.toml").write_text(
        VICTORIA_TOML.format(seed=SEED, labels="\n".join(entries), sx=sx, sy=sy)
    )

    for name, drawn in (("melas", melas), ("victoria", vic)):
        lm = load_map(HERE / f"{name}.toml")
        for k, prop in enumerate(lm.propositions, start=1):
            if not np.array_equal(lm.labels == k, drawn[prop]):
                raise SystemExit(f"{name}: label {prop} does not read back as drawn")
        counts = ", ".join(f"{p or 'none'}={c}" for p, c in lm.pixel_counts().items())
        size = (HERE / f"{name}.png").stat().st_size
        print(f"{name}: {lm.shape[1]}x{lm.shape[0]} px, {size / 1024:.0f} KiB, {counts}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
