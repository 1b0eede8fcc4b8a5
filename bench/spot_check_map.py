"""Draw the spot-check map of docs/results.md: a map that is not in the suite, for training a
user's mission with the defaults, as a newcomer would (``ltlsynth synthesize`` with no flags
but the budget).

    .venv/bin/python bench/spot_check_map.py OUT_DIR

writes OUT_DIR/map.png, map.toml (300 × 200 m, D = 5 m, random safe starts, max_steps 1500:
a guess as a user would make it) and two missions: patrol.ltl (``G F a & G F b & G !u``,
recurrence) and settle.ltl (``F a & F G b & G !u``, an LDBA with an ε-edge). An unsafe wall
crosses the map with two 14 m gaps, with three more unsafe obstacles; a and b are discs of
radius 11 m in opposite corners.
"""

from __future__ import annotations

import sys
from pathlib import Path

import cv2
import numpy as np

RED, GREEN, BLUE = (40, 40, 214), (0, 200, 0), (255, 120, 0)  # BGR of #d62828, #00c800, #0078ff

LEGEND = """image = "map.png"
unit = "m"
width = 300.0
height = 200.0
step_length = 5.0
max_steps = 1500

[start]
kind = "random-safe"

[labels]
u = { colour = "#d62828", tolerance = 40 }
a = { colour = "#00c800", tolerance = 40 }
b = { colour = "#0078ff", tolerance = 40 }
"""

MISSIONS = {"patrol.ltl": "G F a & G F b & G !u\n", "settle.ltl": "F a & F G b & G !u\n"}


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


def main(argv: list[str]) -> int:
    """Write the map, its legend and the missions into the folder argv[0]."""
    if len(argv) != 1:
        print(__doc__.strip().splitlines()[3].strip(), file=sys.stderr)
        return 2
    out = Path(argv[0])
    out.mkdir(parents=True, exist_ok=True)
    cv2.imwrite(str(out / "map.png"), draw())
    (out / "map.toml").write_text(LEGEND)
    for name, text in MISSIONS.items():
        (out / name).write_text(text)
    print(f"wrote {out}/map.png, map.toml, {', '.join(MISSIONS)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
