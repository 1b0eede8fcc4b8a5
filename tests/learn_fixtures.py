"""Small maps and hand-built LDBAs for the learner tests (no translation needed).

``reach_avoid`` is the mission ``F g & G !u`` on a 20 × 20 m map: the goal g is a square in the
right half, the unsafe strip u lies between it and the start region on the left.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import cv2
import env_automata  # noqa: F401  (registers a Def. 7 stand-in if automata.frontier is missing)
import numpy as np

from ltlsynth.automata.model.alphabet import Alphabet
from ltlsynth.automata.model.automaton import Automaton
from ltlsynth.automata.model.ldba import LDBA
from ltlsynth.env.maps import LabelledMap, StartSpec, load_map
from ltlsynth.learn.config import DDPGConfig
from ltlsynth.learn.modular_ddpg import Budget
from ltlsynth.learn.run import synthesize

SPEC = "F g & G !u\n"
"""The reach-avoid mission of ``reach_avoid_ldba`` as spec text (run folders keep it)."""
TINY = DDPGConfig(
    num_envs=8,
    hidden=(32, 32),
    learning_starts=64,
    batch_size=32,
    log_every=5,
    checkpoint_every=20,
    seed=3,
)
"""A learner small enough for a few hundred steps of smoke training."""

COLOURS = {"g": (40, 200, 40), "u": (200, 40, 40), "t1": (40, 40, 200), "t2": (200, 200, 40)}


def reach_avoid_ldba() -> LDBA:
    """``F g & G !u`` over exclusive {g, u}: 0 waits for g, 1 accepting (loops on ¬u), 2 sink."""
    al = Alphabet.of(["g", "u"], exclusive=["g", "u"])
    g, u = al.ap("g"), al.ap("u")
    edges = [
        (0, 0, al.negate(g | u)),
        (0, 1, g),
        (0, 2, u),
        (1, 1, al.negate(u)),
        (1, 2, u),
        (2, 2, al.true),
    ]
    aut = Automaton.build(al, 3, [0], edges, [[1]])
    return LDBA(aut, q_n=frozenset(), q_d=frozenset(range(3)), sinks=frozenset({2}))


def reach_avoid_labels(size: int = 20) -> np.ndarray:
    """Label grid: 1 = g (right square), 2 = u (a wall with a gap), 0 elsewhere."""
    labels = np.zeros((size, size), np.int16)
    labels[6:14, 14:19] = 1
    labels[0:13, 9:11] = 2
    return labels


def open_reach_avoid_labels(size: int = 20) -> np.ndarray:
    """Like ``reach_avoid_labels`` with a shorter wall (rows 0..6): the learning-test map."""
    labels = np.zeros((size, size), np.int16)
    labels[6:14, 14:19] = 1
    labels[0:7, 9:11] = 2
    return labels


def make_map(
    labels: np.ndarray,
    propositions: tuple[str, ...],
    *,
    width: float = 20.0,
    step: float = 1.5,
    max_steps: int = 60,
    start: StartSpec | None = None,
) -> LabelledMap:
    """A LabelledMap straight from a label grid (no image file)."""
    rows, cols = labels.shape
    return LabelledMap(
        labels=labels,
        propositions=propositions,
        width_m=width,
        height_m=width * rows / cols,
        step_length_m=step,
        start=start or StartSpec("region", region=(0.5, 0.5, 6.0, 19.5)),
        max_steps=max_steps,
        image_path=Path("map.png"),
        legend_path=Path("map.toml"),
    )


def write_map_files(
    folder: Path, labels: np.ndarray, propositions: tuple[str, ...], *, max_steps: int | None = 60
) -> Path:
    """Write a PNG and its TOML legend for ``labels`` (no ``max_steps`` key for None); returns
    the legend path."""
    rgb = np.full((*labels.shape, 3), 230, np.uint8)
    for k, name in enumerate(propositions, start=1):
        rgb[labels == k] = COLOURS[name]
    cv2.imwrite(str(folder / "map.png"), np.ascontiguousarray(rgb[:, :, ::-1]))
    lines = [
        'image = "map.png"',
        "width = 20",
        f"height = {20 * labels.shape[0] / labels.shape[1]}",
        "step_length = 1.5",
        *([] if max_steps is None else [f"max_steps = {max_steps}"]),
        "[start]",
        'kind = "region"',
        "region = [0.5, 0.5, 6.0, 19.5]",
        "[labels]",
    ]
    for name in propositions:
        r, g, b = COLOURS[name]
        lines.append(f'{name} = {{ colour = "#{r:02x}{g:02x}{b:02x}" }}')
    legend = folder / "map.toml"
    legend.write_text("\n".join(lines) + "\n")
    return legend


def train_reach_avoid(
    legend: Path,
    out: Path,
    steps: int,
    config: DDPGConfig = TINY,
    resume: bool = False,
    **options: Any,
) -> dict:
    """``synthesize`` the reach-avoid mission on the map at ``legend`` for ``steps`` rover-steps
    (``options``: ``until``, ``progress``)."""
    return synthesize(
        spec_text=SPEC,
        ldba=reach_avoid_ldba(),
        lmap=load_map(legend),
        map_path=legend,
        out=out,
        config=config,
        budget=Budget(steps=steps),
        resume=resume,
        **options,
    )
