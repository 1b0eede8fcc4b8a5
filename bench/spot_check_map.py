"""Draw the spot-check map of docs/results.md: a map that is not in the suite, for training a
user's mission with the defaults, as a newcomer would (``ltlsynth synthesize`` with no flags
but the budget).

    .venv/bin/python bench/spot_check_map.py OUT_DIR

writes OUT_DIR/map.png, map.toml (300 × 200 m, D = 5 m, random safe starts, max_steps 1500:
a guess as a user would make it) and two missions: patrol.ltl (``G F a & G F b & G !u``,
recurrence) and settle.ltl (``F a & F G b & G !u``, an LDBA with an ε-edge). An unsafe wall
crosses the map with two 14 m gaps, with three more unsafe obstacles; a and b are discs of
radius 11 m in opposite corners.

It also writes a second map, streaks.png and streaks.toml (200 × 145 m, D = 10 m, a fixed
start: the kind of layout the issue describes), with streaks.ltl, the Melas form ``F(goal1 &
F goal2) & G(goal2 -> G goal2) & G(unsafe -> G unsafe)``: goal2 is a 10 m wide streak that the
rover must stay in, one step length across.

And a third, zigzag.png and zigzag.toml (250 × 180 m, D = 6 m, random safe starts, no
``max_steps``: the limit is planned for the mission), with patrol3.ltl, ``G F a & G F b &
G F c & G !u``: two unsafe walls leave a zigzag through the map, a in the north-west, b in the
east between the walls, c in the south-west.
"""

from __future__ import annotations

import sys
from pathlib import Path

import cv2
import numpy as np

RED, GREEN, BLUE, YELLOW = (40, 40, 214), (0, 200, 0), (255, 120, 0), (0, 200, 240)  # BGR

MISSIONS = {
    "patrol.ltl": "G F a & G F b & G !u\n",
    "settle.ltl": "F a & F G b & G !u\n",
    "streaks.ltl": "F(goal1 & F goal2) & G(goal2 -> G goal2) & G(unsafe -> G unsafe)\n",
    "patrol3.ltl": "G F a & G F b & G F c & G !u\n",
}

HEX = {RED: "#d62828", GREEN: "#00c800", BLUE: "#0078ff", YELLOW: "#f0c800"}  # as RGB


def legend(
    image: str,
    size: tuple[float, float],
    step: float,
    labels: dict[str, tuple[int, int, int]],
    *,
    max_steps: int | None = None,
    start: tuple[float, float] | None = None,
) -> str:
    """A legend TOML in metres: random safe starts unless ``start`` (a point); no
    ``max_steps`` key for None (the limit is then planned for the mission)."""
    lines = [f'image = "{image}"', 'unit = "m"', f"width = {size[0]:.1f}"]
    lines += [f"height = {size[1]:.1f}", f"step_length = {step:.1f}"]
    lines += [] if max_steps is None else [f"max_steps = {max_steps}"]
    lines += ["", "[start]"]
    if start is None:
        lines.append('kind = "random-safe"')
    else:
        lines += ['kind = "point"', f"at = [{start[0]:.1f}, {start[1]:.1f}]"]
    lines += ["", "[labels]"]
    lines += [f'{name} = {{ colour = "{HEX[c]}", tolerance = 40 }}' for name, c in labels.items()]
    return "\n".join(lines) + "\n"


LEGEND = legend("map.png", (300, 200), 5, {"u": RED, "a": GREEN, "b": BLUE}, max_steps=1500)
ZIGZAG_LEGEND = legend("zigzag.png", (250, 180), 6, {"u": RED, "a": GREEN, "b": BLUE, "c": YELLOW})
STREAKS_LEGEND = legend(
    "streaks.png",
    (200, 145),
    10,
    {"unsafe": RED, "goal1": GREEN, "goal2": BLUE},
    max_steps=800,
    start=(40, 20),
)


def draw() -> np.ndarray:
    """The 300 × 200 px map image (1 px = 1 m), BGR."""
    img = np.full((200, 300, 3), 255, np.uint8)
    img[95:107, :] = RED  # the wall, with two gaps
    img[95:107, 60:74] = 255
    img[95:107, 215:227] = 255
    cv2.circle(img, (150, 50), 18, RED, -1)
    cv2.circle(img, (120, 160), 14, RED, -1)
    cv2.rectangle(img, (250, 20), (262, 80), RED, -1)
    cv2.circle(img, (30, 30), 11, GREEN, -1)
    cv2.circle(img, (275, 175), 11, BLUE, -1)
    return img


def draw_streaks() -> np.ndarray:
    """The 200 × 145 px streaks map (1 px = 1 m), BGR: a diagonal unsafe slope and an unsafe
    block, goal1 a streak on the right, goal2 one on the left."""
    img = np.full((145, 200, 3), 255, np.uint8)
    cv2.fillPoly(img, [np.array([[60, 0], [80, 0], [120, 90], [100, 90]])], RED)
    cv2.rectangle(img, (140, 110), (200, 145), RED, -1)
    cv2.rectangle(img, (170, 20), (180, 70), GREEN, -1)
    cv2.rectangle(img, (15, 90), (25, 135), BLUE, -1)
    return img


def draw_zigzag() -> np.ndarray:
    """The 250 × 180 px zigzag map (1 px = 1 m), BGR: a wall from the west edge and one from
    the east edge, a rock, and three targets a, b, c on the way."""
    img = np.full((180, 250, 3), 235, np.uint8)
    img[60:70, 0:180] = RED
    img[120:130, 70:250] = RED
    cv2.circle(img, (200, 30), 12, RED, -1)
    cv2.circle(img, (30, 30), 9, GREEN, -1)
    cv2.circle(img, (220, 95), 9, BLUE, -1)
    cv2.circle(img, (40, 160), 9, YELLOW, -1)
    return img


def main(argv: list[str]) -> int:
    """Write the map, its legend and the missions into the folder argv[0]."""
    if len(argv) != 1:
        print(__doc__.strip().splitlines()[3].strip(), file=sys.stderr)
        return 2
    out = Path(argv[0])
    out.mkdir(parents=True, exist_ok=True)
    cv2.imwrite(str(out / "map.png"), draw())
    (out / "map.toml").write_text(LEGEND)
    cv2.imwrite(str(out / "streaks.png"), draw_streaks())
    (out / "streaks.toml").write_text(STREAKS_LEGEND)
    cv2.imwrite(str(out / "zigzag.png"), draw_zigzag())
    (out / "zigzag.toml").write_text(ZIGZAG_LEGEND)
    for name, text in MISSIONS.items():
        (out / name).write_text(text)
    print(
        f"wrote {out}/map.png, map.toml, streaks.png, streaks.toml, zigzag.png, zigzag.toml, "
        f"{', '.join(MISSIONS)}"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
