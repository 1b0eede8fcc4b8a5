"""Pictures of a run with opencv: paths over the map coloured by automaton state (the paper's
Figs. 5–6), an mp4 animation of them, and learning curves from metrics.csv."""

from __future__ import annotations

import csv
import io
import math
import warnings
from collections.abc import Sequence
from pathlib import Path

import cv2
import numpy as np

from ltlsynth.automata.io.files import replacing, write_atomic
from ltlsynth.env.maps import LabelledMap, read_rgb
from ltlsynth.errors import CheckpointError, LtlsynthError, WriteError

__all__ = ["draw_paths", "draw_values", "map_canvas", "plot_curves", "write_image", "write_video"]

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
CURVE_COLUMNS = ("success_rate", "fail_rate", "mean_return")
"""metrics.csv columns ``plot`` draws (besides env_steps, the x axis); a missing one is skipped."""
LABEL_COLOURS = [(60, 60, 220), (60, 180, 60), (220, 120, 40), (40, 200, 220), (200, 60, 200)]


def state_colour(q: int, sinks: np.ndarray) -> tuple[int, int, int]:
    """Drawing colour of automaton state q."""
    if sinks[q]:
        return (0, 0, 0)
    return PALETTE[q % len(PALETTE)]


def map_canvas(lmap: LabelledMap, min_width: int = 800) -> tuple[np.ndarray, float]:
    """The map image (BGR, upscaled to at least ``min_width``) and pixels per metre."""
    try:
        rgb = read_rgb(lmap.image_path)
        img = np.ascontiguousarray(rgb[:, :, ::-1])
        if img.shape[:2] != lmap.labels.shape:
            raise LtlsynthError("image/label shape mismatch")
    except LtlsynthError:
        img = np.full((*lmap.labels.shape, 3), 235, np.uint8)
        for k in range(1, len(lmap.propositions) + 1):
            img[lmap.labels == k] = LABEL_COLOURS[(k - 1) % len(LABEL_COLOURS)]
    # outline the labelled areas so targets and unsafe regions stay visible under the paths
    scale = max(1, int(np.ceil(min_width / img.shape[1])))
    big = cv2.resize(
        img, (img.shape[1] * scale, img.shape[0] * scale), interpolation=cv2.INTER_NEAREST
    )
    labels = cv2.resize(
        lmap.labels.astype(np.uint8), (big.shape[1], big.shape[0]), interpolation=cv2.INTER_NEAREST
    )
    for k in range(1, len(lmap.propositions) + 1):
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


def legend(img: np.ndarray, num_states: int, sinks: np.ndarray) -> np.ndarray:
    """A key of the automaton-state colours in the top-left corner."""
    y = 18
    for q in range(num_states):
        cv2.rectangle(img, (8, y - 10), (22, y + 2), state_colour(q, sinks), -1)
        text = f"q{q}" + (" (sink)" if sinks[q] else "")
        cv2.putText(img, text, (28, y), cv2.FONT_HERSHEY_SIMPLEX, 0.45, (0, 0, 0), 1, cv2.LINE_AA)
        y += 18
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


def _cell(text: str | None) -> float:
    try:
        return float(text) if text is not None else math.nan
    except (TypeError, ValueError):
        return math.nan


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


def _read_metrics(path: Path) -> dict[str, np.ndarray]:
    """metrics.csv as numeric columns (a bad cell reads as NaN); CheckpointError naming the file
    when it is missing, not UTF-8 CSV, empty, or has no ``env_steps`` column."""
    if not path.is_file():
        raise CheckpointError(f"no metrics file at {path}")
    try:
        text = path.read_bytes().decode("utf-8")
        rows = list(csv.DictReader(io.StringIO(text, newline="")))
    except OSError as exc:
        raise CheckpointError(f"{path}: cannot read: {exc.strerror or exc}") from None
    except UnicodeDecodeError as exc:
        raise CheckpointError(f"{path}: not UTF-8 text (byte {exc.start})") from None
    except csv.Error as exc:
        raise CheckpointError(f"{path}: not a CSV file ({exc})") from None
    if not rows:
        raise CheckpointError(f"{path}: no metrics rows yet")
    keys = [k for k in rows[0] if isinstance(k, str)]
    if "env_steps" not in keys:
        raise CheckpointError(f"{path}: no 'env_steps' column (the x axis of every curve)")
    out = {key: np.array([_cell(r.get(key)) for r in rows]) for key in keys}
    keep = np.isfinite(out["env_steps"])
    if not keep.any():
        raise CheckpointError(f"{path}: no row has a number in column 'env_steps'")
    return {k: v[keep] for k, v in out.items()}


_BIG = 1e300


def _panel(
    w: int,
    h: int,
    x: np.ndarray,
    ys: Sequence[tuple[str, np.ndarray, tuple[int, int, int]]],
    title: str,
    xlabel: str,
) -> np.ndarray:
    """One line chart with axes, ticks and a key, drawn with opencv."""
    img = np.full((h, w, 3), 255, np.uint8)
    left, right, top, bottom = 70, 20, 30, 45
    x = np.clip(x, -_BIG, _BIG)  # a hand-edited 1e308 must not overflow the axis arithmetic
    ys = [(name, np.clip(y, -_BIG, _BIG), colour) for name, y, colour in ys]
    x0, x1 = float(x.min()), float(x.max())
    if not x1 > x0:
        x1 = x0 + max(1.0, abs(x0))
    allv = np.concatenate([y for _, y, _ in ys] + [np.zeros(0)])
    allv = allv[np.isfinite(allv)]
    y0, y1 = (float(allv.min()), float(allv.max())) if allv.size else (0.0, 1.0)
    if y1 - y0 < 1e-9 * max(1.0, abs(y0)):
        pad = max(0.5, abs(y0))
        y0, y1 = y0 - pad, y1 + pad

    def px(xv: np.ndarray, yv: np.ndarray) -> np.ndarray:
        u = left + (xv - x0) / (x1 - x0) * (w - left - right)
        v = h - bottom - (yv - y0) / (y1 - y0) * (h - top - bottom)
        return np.stack([u, v], -1).astype(np.int32)

    cv2.rectangle(img, (left, top), (w - right, h - bottom), (0, 0, 0), 1)
    font = cv2.FONT_HERSHEY_SIMPLEX
    for i in range(5):
        yv = y0 + (y1 - y0) * i / 4
        u, v = px(np.array([x0]), np.array([yv]))[0]
        cv2.line(img, (left - 4, int(v)), (w - right, int(v)), (225, 225, 225), 1)
        cv2.putText(img, f"{yv:.3g}", (5, int(v) + 4), font, 0.4, (0, 0, 0), 1, cv2.LINE_AA)
        xv = x0 + (x1 - x0) * i / 4
        u, v = px(np.array([xv]), np.array([y0]))[0]
        cv2.putText(
            img, f"{xv:.3g}", (int(u) - 15, h - bottom + 16), font, 0.4, (0, 0, 0), 1, cv2.LINE_AA
        )
    cv2.putText(img, title, (left, 20), font, 0.55, (0, 0, 0), 1, cv2.LINE_AA)
    cv2.putText(img, xlabel, (w // 2 - 30, h - 10), font, 0.45, (0, 0, 0), 1, cv2.LINE_AA)
    for k, (name, y, colour) in enumerate(ys):
        ok = np.isfinite(y)  # a greedy check is NaN before its first run
        if not ok.any():
            continue
        pts = px(x[ok], y[ok])
        cv2.polylines(img, [pts.reshape(-1, 1, 2)], False, colour, 2, cv2.LINE_AA)
        cv2.putText(
            img, name, (w - right - 150, top + 18 + 16 * k), font, 0.45, colour, 1, cv2.LINE_AA
        )
    return img


def plot_curves(metrics_csv: str | Path, out: str | Path) -> Path:
    """Learning curves (rolling success/fail rates, the greedy checks where the run made them,
    and mean return vs rover-steps) as an image."""
    path = Path(metrics_csv)
    m = _read_metrics(path)
    x = m["env_steps"]
    missing = [c for c in CURVE_COLUMNS if c not in m]
    if missing:
        warnings.warn(
            f"{path}: no column {', '.join(map(repr, missing))}; its curve is left out",
            UserWarning,
            stacklevel=2,
        )
    nan = np.full(x.shape, np.nan)
    rates = [
        ("success (last 100)", m.get("success_rate", nan), (44, 160, 44)),
        ("fail (last 100)", m.get("fail_rate", nan), (40, 39, 214)),
    ]
    if "eval_success" in m and np.isfinite(m["eval_success"]).any():
        rates.append(("greedy success", m["eval_success"], (0, 0, 0)))
    top = _panel(900, 340, x, rates, "Episode outcomes", "rover-steps")
    bottom = _panel(
        900,
        300,
        x,
        [("mean return", m.get("mean_return", nan), (180, 119, 31))],
        "Return (last 100 episodes)",
        "rover-steps",
    )
    return write_image(out, np.vstack([top, bottom]))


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
    labels = cv2.resize(
        lmap.labels.astype(np.uint8), (big.shape[1], big.shape[0]), interpolation=cv2.INTER_NEAREST
    )
    for k in range(1, len(lmap.propositions) + 1):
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
