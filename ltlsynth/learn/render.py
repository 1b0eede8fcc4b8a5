"""Pixel pictures of a run with opencv: the map as an image, paths over it coloured by automaton
state (the paper's Figs. 5–6) for the mp4 animation of ``render --video``, and the ceiling of
``bound`` over the map. The figures with axes and keys are ``paths_figure`` and ``curves``."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from ltlsynth.automata.io.files import replacing, write_atomic
from ltlsynth.env.maps import LabelledMap, read_rgb
from ltlsynth.errors import LtlsynthError, WriteError

__all__ = [
    "PALETTE",
    "draw_paths",
    "draw_values",
    "label_colour",
    "map_canvas",
    "map_image",
    "state_colour",
    "write_image",
    "write_video",
]

# BGR colours per automaton state (tab10-like without red), sinks drawn black.
PALETTE = [  # no red: maps usually draw the unsafe area red
    (180, 119, 31),
    (14, 127, 255),
    (44, 160, 44),
    (189, 103, 148),
    (75, 86, 140),
    (194, 119, 227),
    (127, 127, 127),
    (34, 189, 188),
    (207, 190, 23),
]
LABEL_COLOURS = [(60, 60, 220), (60, 180, 60), (220, 120, 40), (40, 200, 220), (200, 60, 200)]


def state_colour(q: int, sinks: np.ndarray) -> tuple[int, int, int]:
    """Drawing colour of automaton state q."""
    if sinks[q]:
        return (0, 0, 0)
    return PALETTE[q % len(PALETTE)]


def label_colour(lmap: LabelledMap, k: int) -> tuple[int, int, int]:
    """RGB colour of label class k ≥ 1: the first legend colour that paints it, or a stock one
    (a map built without a legend)."""
    colours = lmap.class_colours(k)
    if colours:
        red, green, blue = colours[0]
        return (int(red), int(green), int(blue))
    blue, green, red = LABEL_COLOURS[(k - 1) % len(LABEL_COLOURS)]
    return (red, green, blue)


def _readable_image(lmap: LabelledMap) -> np.ndarray | None:
    """The map's RGB image when it can be read and matches the label grid, else None."""
    try:
        rgb = read_rgb(lmap.image_path)
    except LtlsynthError:
        return None
    return rgb if rgb.shape[:2] == lmap.labels.shape else None


def map_image(lmap: LabelledMap) -> np.ndarray:
    """The map's image (RGB, one pixel per label cell); when it cannot be read or its size is not
    the label grid's, the label classes painted in their colours on grey instead."""
    rgb = _readable_image(lmap)
    if rgb is not None:
        return rgb
    img = np.full((*lmap.labels.shape, 3), 235, np.uint8)
    for k in range(1, len(lmap.classes)):
        img[lmap.labels == k] = label_colour(lmap, k)
    return img


def map_canvas(lmap: LabelledMap, min_width: int = 800) -> tuple[np.ndarray, float]:
    """The map image (BGR, upscaled to at least ``min_width``) and pixels per metre."""
    img = np.ascontiguousarray(map_image(lmap)[:, :, ::-1])
    # outline the labelled areas so targets and unsafe regions stay visible under the paths
    scale = max(1, int(np.ceil(min_width / img.shape[1])))
    big = cv2.resize(
        img, (img.shape[1] * scale, img.shape[0] * scale), interpolation=cv2.INTER_NEAREST
    )
    labels = cv2.resize(lmap.labels, (big.shape[1], big.shape[0]), interpolation=cv2.INTER_NEAREST)
    for k in range(1, len(lmap.classes)):
        mask = (labels == k).astype(np.uint8)
        contours, _ = cv2.findContours(mask, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
        cv2.drawContours(big, contours, -1, (30, 30, 30), 1)
    return big, big.shape[1] / lmap.width_m


def _pix(p: np.ndarray, ppm: float) -> tuple[int, int]:
    return round(p[0] * ppm), round(p[1] * ppm)


def draw_paths(
    canvas: np.ndarray,
    ppm: float,
    positions: np.ndarray,
    states: np.ndarray,
    sinks: np.ndarray,
    upto: int | None = None,
) -> np.ndarray:
    """Draw each rover's path (positions [T, N, 2], states [T, N]) coloured by automaton state."""
    img = canvas.copy()
    t_end = positions.shape[0] if upto is None else min(upto, positions.shape[0])
    for n in range(positions.shape[1]):
        for t in range(1, t_end):
            a, b = positions[t - 1, n], positions[t, n]
            if np.array_equal(a, b) and states[t, n] == states[t - 1, n]:
                continue
            colour = state_colour(int(states[t, n]), sinks)
            cv2.line(img, _pix(a, ppm), _pix(b, ppm), colour, 2, cv2.LINE_AA)
        cv2.circle(img, _pix(positions[0, n], ppm), 6, (255, 255, 255), -1)
        cv2.circle(img, _pix(positions[0, n], ppm), 6, (0, 0, 0), 2)
        end = positions[t_end - 1, n]
        cv2.drawMarker(img, _pix(end, ppm), (0, 0, 0), cv2.MARKER_CROSS, 12, 2)
    return img


def write_image(path: str | Path, img: np.ndarray) -> Path:
    """Encode by the file suffix (.png/.jpg) and write atomically."""
    path = Path(path)
    ext = path.suffix.lower() or ".png"
    ok, data = cv2.imencode(ext, img)
    if not ok:
        raise LtlsynthError(f"cannot encode an image as {ext!r} for {path}")
    write_atomic(path, data.tobytes())
    return path


def write_video(
    path: str | Path,
    canvas: np.ndarray,
    ppm: float,
    positions: np.ndarray,
    states: np.ndarray,
    sinks: np.ndarray,
    fps: int = 30,
    max_frames: int = 600,
) -> Path:
    """An mp4 of the paths being drawn step by step (opencv's mp4v codec), written all or
    nothing: into a temporary file beside ``path``, read back to count its frames, synced and
    renamed; WriteError (and no file at ``path``) when any of that fails."""
    path = Path(path)
    h, w = canvas.shape[:2]
    h2, w2 = h - h % 2, w - w % 2
    t_total = positions.shape[0]
    stride = max(1, int(np.ceil(t_total / max_frames)))
    frames = [*range(1, t_total + 1, stride), t_total]
    with replacing(path, suffix=path.suffix or ".mp4") as tmp:
        writer = cv2.VideoWriter(str(tmp), cv2.VideoWriter_fourcc(*"mp4v"), fps, (w2, h2))
        if not writer.isOpened():
            raise WriteError(f"cannot write {path}: opencv cannot open an mp4 writer there")
        try:
            for t in frames:
                frame = draw_paths(canvas, ppm, positions, states, sinks, upto=t)
                writer.write(np.ascontiguousarray(frame[:h2, :w2]))
        finally:
            writer.release()
        written = _frame_count(tmp)
        if written != len(frames):
            raise WriteError(
                f"cannot write {path}: the video holds {written} of {len(frames)} frames "
                "(disk full?)"
            )
    return path


def _frame_count(path: Path) -> int:
    """Frames opencv reads back from a video file (0 when it cannot open it)."""
    cap = cv2.VideoCapture(str(path))
    try:
        if not cap.isOpened():
            return 0
        count = 0
        while cap.grab():
            count += 1
        return count
    finally:
        cap.release()


def draw_values(lmap: LabelledMap, start_value: np.ndarray, min_width: int = 800) -> np.ndarray:
    """The probability [H, W] (NaN where no start is possible) as a colour map over the map
    (viridis: dark 0, yellow 1; grey where NaN), labelled areas outlined, with a scale bar."""
    shown = np.nan_to_num(start_value, nan=0.0)
    img = cv2.applyColorMap(np.round(shown * 255).astype(np.uint8), cv2.COLORMAP_VIRIDIS)
    img[np.isnan(start_value)] = (128, 128, 128)
    img = cv2.resize(
        img, (lmap.labels.shape[1], lmap.labels.shape[0]), interpolation=cv2.INTER_NEAREST
    )
    scale = max(1, int(np.ceil(min_width / img.shape[1])))
    big = cv2.resize(
        img, (img.shape[1] * scale, img.shape[0] * scale), interpolation=cv2.INTER_NEAREST
    )
    labels = cv2.resize(lmap.labels, (big.shape[1], big.shape[0]), interpolation=cv2.INTER_NEAREST)
    for k in range(1, len(lmap.classes)):
        contours, _ = cv2.findContours(
            (labels == k).astype(np.uint8), cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE
        )
        cv2.drawContours(big, contours, -1, (255, 255, 255), 1)
    bar = cv2.applyColorMap(
        np.tile(np.linspace(0, 255, big.shape[1]).astype(np.uint8), (24, 1)), cv2.COLORMAP_VIRIDIS
    )
    for frac in (0.0, 0.5, 1.0):
        x = min(int(frac * (big.shape[1] - 1)), big.shape[1] - 40)
        cv2.putText(
            bar, f"{frac:g}", (x + 2, 17), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (255, 255, 255), 1
        )
    return np.concatenate([big, bar], axis=0)
