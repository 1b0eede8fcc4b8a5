"""Labelled maps: an image plus a TOML legend that binds each proposition to colours.

A map is the paper's "satellite image as the MDP": its area is the state space and
the colour of the pixel under the rover gives the label L(s). The legend names the
physical size of the image, the step length D, the start rule and the episode limit.
A label is one integer class per pixel: 0 = unlabelled, k = the k-th proposition of the
legend alone, and, after those, the sets of several propositions that some pixels carry (a
colour listed under two bindings: a sample site on a slope). Two bindings that match one
pixel through different colours are an error (checked on load): overlapping tolerances are
a slip, not a label.

Coordinates are metres with the origin at the image's top-left corner, x along the
columns (rightwards) and y along the rows (downwards). Pixel rule: the position
(x, y) lies in column ``floor(x / width * W)`` and row ``floor(y / height * H)``,
clipped into the image, so the right and bottom edges belong to the last pixel.
"""

from __future__ import annotations

import math
import os
import re
import tomllib
import warnings
from collections.abc import Iterable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np

from ltlsynth.errors import MapError
from ltlsynth.sysmem import available_bytes

__all__ = [
    "Binding",
    "LabelledMap",
    "MapWarning",
    "StartSpec",
    "classify_pixels",
    "load_map",
    "parse_colour",
]

UNITS = {"m": 1.0, "km": 1000.0}
START_KINDS = ("point", "region", "random-safe")
TOP_KEYS = ("image", "width", "height", "unit", "step_length", "max_steps", "start", "labels")
MIN_LENGTH_M = 1e-3
"""Shortest width, height or step length a legend may give (a millimetre)."""
MAX_LENGTH_M = 1e9
"""Longest one (a million km): beyond, areas and pixel sizes lose their meaning."""
MAX_PIXELS = 2**28
"""Most pixels a map image may have (16384 × 16384); label classes take one byte each."""
BYTES_PER_PIXEL = 12
"""Peak bytes per pixel while loading: the decoded image (3-4), RGB (3), labels (1), masks."""
MAX_STEPS = 10_000_000
"""Longest episode limit a legend may give."""
_NAME = re.compile(r"[a-z_][A-Za-z0-9_]*\Z")
_HEX = re.compile(r"#?([0-9a-fA-F]{6})\Z")


class MapWarning(UserWarning):
    """A legend that is usable but probably not what was meant (e.g. an unused binding)."""


@dataclass(frozen=True)
class Binding:
    """One proposition's colours (RGB triples) and the per-channel tolerance that matches them."""

    name: str
    colours: tuple[tuple[int, int, int], ...]
    tolerance: int


@dataclass(frozen=True)
class StartSpec:
    """Where episodes start: a fixed ``point``, uniformly in a ``region``, or ``random-safe``.

    ``point`` is (x, y) and ``region`` is (x0, y0, x1, y1), both in metres. Random starts
    (region and random-safe) only use pixels whose label does not send the automaton's
    initial state into a non-accepting sink.
    """

    kind: Literal["point", "region", "random-safe"]
    point: tuple[float, float] | None = None
    region: tuple[float, float, float, float] | None = None


@dataclass(frozen=True, eq=False)
class LabelledMap:
    """A validated map: the label class of every pixel, its physical scale and mission defaults."""

    labels: np.ndarray
    propositions: tuple[str, ...]
    width_m: float
    height_m: float
    step_length_m: float
    start: StartSpec
    max_steps: int
    image_path: Path
    legend_path: Path
    unit: str = "m"
    bindings: tuple[Binding, ...] = ()
    max_steps_given: bool = True
    """Whether the legend sets ``max_steps``; without it the commands that train plan one from
    the mission (``ltlsynth.env.horizon``) and ``max_steps`` is the plain default."""
    classes: tuple[frozenset[str], ...] = ()
    """The propositions of each label class: the empty set for none, then each proposition alone,
    then the combinations some pixels carry (left out: the propositions alone)."""

    def __post_init__(self) -> None:
        if not self.classes:
            object.__setattr__(self, "classes", _single_classes(self.propositions))

    def class_name(self, k: int) -> str:
        """Label class k as text: its propositions in legend order joined by ``&`` ("" for 0)."""
        return " & ".join(name for name in self.propositions if name in self.classes[k])

    def class_colours(self, k: int) -> list[tuple[int, int, int]]:
        """The legend colours that paint label class k ≥ 1: listed under each of its
        propositions and under no other (a proposition's own colours, a combination's shared
        one)."""
        mine = [b.colours for b in self.bindings if b.name in self.classes[k]]
        others = {c for b in self.bindings if b.name not in self.classes[k] for c in b.colours}
        first = mine[0] if mine else ()
        return [c for c in first if c not in others and all(c in cs for cs in mine)]

    @property
    def exclusive(self) -> tuple[str, ...]:
        """The propositions that share no pixel with another: at most one of them holds at a
        time, the alphabet's constraint when a mission is translated for this map."""
        shared = set().union(*(c for c in self.classes if len(c) > 1))
        return tuple(name for name in self.propositions if name not in shared)

    @property
    def shape(self) -> tuple[int, int]:
        """(rows, columns) of the label grid."""
        return (int(self.labels.shape[0]), int(self.labels.shape[1]))

    def pixel_of(self, xy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(row, column) of positions ``xy[..., 2]`` in metres, by the module's pixel rule."""
        xy = np.asarray(xy, dtype=np.float64)
        rows, cols = self.shape
        col = np.clip(np.floor(xy[..., 0] * (cols / self.width_m)), 0, cols - 1).astype(np.intp)
        row = np.clip(np.floor(xy[..., 1] * (rows / self.height_m)), 0, rows - 1).astype(np.intp)
        return row, col

    def label_at(self, xy: np.ndarray) -> np.ndarray:
        """Label class (an index into ``classes``) at positions ``xy[..., 2]`` (m)."""
        row, col = self.pixel_of(xy)
        return self.labels[row, col].astype(np.int64)

    def label_index(self, name: str) -> int:
        """Label class of proposition ``name`` alone (k ≥ 1); MapError if the legend does not
        bind it."""
        try:
            return self.propositions.index(name) + 1
        except ValueError:
            raise MapError(
                f"{self.legend_path}: proposition {name!r} is bound by no label "
                f"(legend binds: {', '.join(self.propositions)})"
            ) from None

    def pixel_counts(self) -> dict[str, int]:
        """Number of pixels per label class (``class_name``), ``""`` for the unlabelled ones."""
        counts = np.bincount(self.labels.ravel(), minlength=len(self.classes))
        return {self.class_name(k): int(counts[k]) for k in range(len(self.classes))}

    def check_propositions(self, aps: Iterable[str]) -> None:
        """MapError for a formula proposition the legend lacks; MapWarning per unused binding."""
        aps = set(aps)
        missing = sorted(aps - set(self.propositions))
        if missing:
            raise MapError(
                f"{self.legend_path}: the formula's proposition {missing[0]!r} is bound by no "
                f"label of the legend (legend binds: {', '.join(self.propositions)})"
            )
        for name in self.propositions:
            if name not in aps:
                warnings.warn(
                    f"{self.legend_path}: label {name!r} is not used by the formula",
                    MapWarning,
                    stacklevel=2,
                )

    def format_point(self, xy: tuple[float, float]) -> str:
        """A position in the legend's unit, for messages."""
        s = UNITS[self.unit]
        return f"({xy[0] / s:g}, {xy[1] / s:g}) {self.unit}"


def parse_colour(text: Any, where: str) -> tuple[int, int, int]:
    """RGB triple of a ``#rrggbb`` string; MapError naming ``where`` otherwise."""
    m = _HEX.match(text) if isinstance(text, str) else None
    if not m:
        raise MapError(f"{where}: colour {text!r} is not a hex colour like '#c83232'")
    v = int(m.group(1), 16)
    return (v >> 16 & 255, v >> 8 & 255, v & 255)


def classify_pixels(
    rgb: np.ndarray,
    bindings: tuple[Binding, ...],
    where: str = "legend",
    image_name: str = "the image",
    clear: np.ndarray | None = None,
) -> tuple[np.ndarray, tuple[frozenset[str], ...]]:
    """The label class of every pixel of an RGB image and the propositions of each class
    (``LabelledMap.classes``): k ≤ len(bindings) when it matches binding k-1 alone, 0 when
    none, and a later class for the pixels that match several bindings, each through a colour
    that both list (under the smaller tolerance).

    A pixel matches a colour when every channel differs by at most the tolerance; pixels in
    ``clear`` (fully transparent) match nothing. The result is uint8 (one byte per pixel;
    uint16 beyond 255 classes). Raises MapError when a binding's colour occurs on no pixel, or
    when two bindings match a pixel through different colours.
    """
    labels = np.zeros(rgb.shape[:2], dtype=np.uint8 if len(bindings) < 256 else np.uint16)
    classes = list(_single_classes([b.name for b in bindings]))
    by_name = {b.name: b for b in bindings}
    channels = [rgb[..., i] for i in range(3)]
    for k, b in enumerate(bindings, start=1):
        hit = np.zeros(rgb.shape[:2], dtype=bool)
        for c in b.colours:
            m = _matches(channels, c, b.tolerance)
            if clear is not None:
                m &= ~clear
            if not m.any():
                raise MapError(
                    f"{where}: labels.{b.name}: colour {_hex(c)} (tolerance {b.tolerance}) "
                    f"occurs on no pixel of {image_name}"
                )
            hit |= m
        clash = hit & (labels != 0)
        labels[hit & ~clash] = k
        for old in np.unique(labels[clash]):  # the classes b's pixels had: each gains b
            mine = clash & (labels == old)
            for name in sorted(classes[old]):
                bad = mine & ~_shared_colours(channels, by_name[name], b)
                if bad.any():
                    r, c = (int(v[0]) for v in np.nonzero(bad))
                    raise MapError(
                        f"{where}: labels.{name} and labels.{b.name} both match "
                        f"{int(bad.sum())} pixel(s) through different colours (first at row "
                        f"{r}, column {c}); make their colours or tolerances disjoint, or list "
                        "one colour under both to give its pixels both labels"
                    )
            joined = classes[old] | {b.name}
            if joined not in classes:
                classes.append(joined)
            if len(classes) > np.iinfo(labels.dtype).max + 1:
                if labels.dtype == np.uint16:
                    raise MapError(f"{where}: the labels combine into more than 65,536 classes")
                labels = labels.astype(np.uint16)
            labels[mine] = classes.index(joined)
    return labels, tuple(classes)


def _single_classes(names: Iterable[str]) -> tuple[frozenset[str], ...]:
    """The label classes of a legend whose bindings share no pixel: none, then each alone."""
    return (frozenset(), *(frozenset((name,)) for name in names))


def _shared_colours(channels: list[np.ndarray], a: Binding, b: Binding) -> np.ndarray:
    """The pixels that match a colour both bindings list, within the smaller tolerance."""
    ok = np.zeros(channels[0].shape, dtype=bool)
    for c in a.colours:
        if c in b.colours:
            ok |= _matches(channels, c, min(a.tolerance, b.tolerance))
    return ok


def _matches(channels: list[np.ndarray], colour: tuple[int, int, int], tol: int) -> np.ndarray:
    """Pixels whose every channel lies within ``tol`` of ``colour`` (bool masks, no int copies)."""
    out: np.ndarray | None = None
    for ch, v in zip(channels, colour, strict=True):
        lo, hi = max(0, v - tol), min(255, v + tol)
        m = (ch >= lo) & (ch <= hi) if (lo, hi) != (0, 255) else np.ones(ch.shape, bool)
        out = m if out is None else np.logical_and(out, m, out=out)
    assert out is not None
    return out


def load_map(toml_path: str | Path) -> LabelledMap:
    """Read and validate a legend and its image; MapError naming the first problem found."""
    path = Path(toml_path)
    if not _is_file(path):
        raise MapError(f"legend file not found: {path}")
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise MapError(f"{path}: cannot read legend: {exc.strerror or exc}") from None
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise MapError(
            f"{path}: not UTF-8 text (byte {exc.start}); save the legend as UTF-8"
        ) from None
    try:
        raw = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise MapError(f"{path}: invalid TOML: {exc}") from None
    except RecursionError:
        raise MapError(f"{path}: invalid TOML: nested too deeply") from None
    where = str(path)
    for key in raw:
        if key not in TOP_KEYS:
            raise MapError(f"{where}: unknown key {key!r} (expected one of {', '.join(TOP_KEYS)})")
    unit = raw.get("unit", "m")
    if not isinstance(unit, str) or unit not in UNITS:
        raise MapError(f'{where}: \'unit\' must be "m" or "km", got {unit!r}')
    scale = UNITS[unit]
    width = _positive(raw, "width", where, unit) * scale
    height = _positive(raw, "height", where, unit) * scale
    step = _positive(raw, "step_length", where, unit) * scale
    max_steps = raw.get("max_steps", 1000)
    if not isinstance(max_steps, int) or isinstance(max_steps, bool) or max_steps < 1:
        raise MapError(f"{where}: 'max_steps' must be a positive integer, got {max_steps!r}")
    if max_steps > MAX_STEPS:
        raise MapError(f"{where}: 'max_steps' must be at most {MAX_STEPS:,}, got {max_steps:,}")
    image_path = _image_path(raw, path, where)
    bindings = _bindings(raw, where)
    start = _start(raw.get("start", {"kind": "random-safe"}), where, scale, width, height, unit)
    rgb, clear = read_rgba(image_path, where)
    labels, classes = classify_pixels(rgb, bindings, where, image_path.name, clear)
    del rgb
    return LabelledMap(
        labels=labels,
        classes=classes,
        propositions=tuple(b.name for b in bindings),
        width_m=width,
        height_m=height,
        step_length_m=step,
        start=start,
        max_steps=max_steps,
        image_path=image_path,
        legend_path=path,
        unit=unit,
        bindings=bindings,
        max_steps_given="max_steps" in raw,
    )


def read_rgb(image_path: Path) -> np.ndarray:
    """The image as an RGB uint8 array (H, W, 3); MapError if opencv cannot decode it."""
    return _read_image(image_path, str(image_path))


def _hex(c: tuple[int, int, int]) -> str:
    return "#{:02x}{:02x}{:02x}".format(*c)


def _positive(raw: dict[str, Any], key: str, where: str, unit: str) -> float:
    if key not in raw:
        raise MapError(f"{where}: missing key {key!r}")
    scale = UNITS[unit]
    v = raw[key]
    if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v) or v <= 0:
        raise MapError(f"{where}: {key!r} must be a positive number, got {v!r}")
    if not MIN_LENGTH_M <= v * scale <= MAX_LENGTH_M:
        raise MapError(
            f"{where}: {key!r} = {v:g} {unit} is out of range: lengths must lie between "
            f"{MIN_LENGTH_M / scale:g} and {MAX_LENGTH_M / scale:g} {unit}"
        )
    return float(v)


def _bindings(raw: dict[str, Any], where: str) -> tuple[Binding, ...]:
    table = raw.get("labels")
    if not isinstance(table, dict) or not table:
        raise MapError(f"{where}: [labels] binds no proposition")
    out = []
    for name, spec in table.items():
        at = f"{where}: labels.{name}"
        if not _NAME.match(name):
            raise MapError(f"{at}: {name!r} is not a proposition name (lower-case identifier)")
        if not isinstance(spec, dict):
            raise MapError(f'{at}: expected a table like {{ colour = "#c83232" }}')
        for key in spec:
            if key not in ("colour", "colours", "tolerance"):
                raise MapError(f"{at}: unknown key {key!r} (expected colour, colours, tolerance)")
        if ("colour" in spec) == ("colours" in spec):
            raise MapError(f"{at}: give exactly one of 'colour' or 'colours'")
        texts = [spec["colour"]] if "colour" in spec else spec["colours"]
        if not isinstance(texts, list) or not texts:
            raise MapError(f"{at}: 'colours' must be a non-empty list of hex colours")
        colours = tuple(parse_colour(t, at) for t in texts)
        tol = spec.get("tolerance", 0)
        if not isinstance(tol, int) or isinstance(tol, bool) or not 0 <= tol <= 255:
            raise MapError(f"{at}: 'tolerance' must be an integer 0..255, got {tol!r}")
        out.append(Binding(name, colours, tol))
    return tuple(out)


def _start(
    spec: Any, where: str, scale: float, width: float, height: float, unit: str
) -> StartSpec:
    if not isinstance(spec, dict):
        raise MapError(f"{where}: [start] must be a table")
    kind = spec.get("kind")
    if kind not in START_KINDS:
        raise MapError(f"{where}: start.kind must be one of {', '.join(START_KINDS)}, got {kind!r}")
    allowed = {"point": {"kind", "at"}, "region": {"kind", "region"}, "random-safe": {"kind"}}
    for key in spec:
        if key not in allowed[kind]:
            raise MapError(f"{where}: start: unexpected key {key!r} for kind {kind!r}")
    size = f"{width / scale:g} × {height / scale:g} {unit}"
    if kind == "point":
        at = _numbers(spec.get("at"), 2, f"{where}: start.at", "[x, y]")
        x, y = at[0] * scale, at[1] * scale
        if not (0 <= x <= width and 0 <= y <= height):
            raise MapError(
                f"{where}: start point ({at[0]:g}, {at[1]:g}) {unit} is outside the {size} map"
            )
        return StartSpec("point", point=(x, y))
    if kind == "region":
        r = _numbers(spec.get("region"), 4, f"{where}: start.region", "[x0, y0, x1, y1]")
        x0, y0, x1, y1 = (v * scale for v in r)
        if not (0 <= x0 < x1 <= width and 0 <= y0 < y1 <= height):
            raise MapError(
                f"{where}: start region [{', '.join(f'{v:g}' for v in r)}] {unit} is empty or "
                f"not inside the {size} map"
            )
        return StartSpec("region", region=(x0, y0, x1, y1))
    return StartSpec("random-safe")


def _numbers(v: Any, n: int, where: str, shape: str) -> list[float]:
    if (
        not isinstance(v, list)
        or len(v) != n
        or not all(isinstance(e, int | float) and not isinstance(e, bool) for e in v)
    ):
        raise MapError(f"{where} must be {shape} (numbers), got {v!r}")
    return [float(e) for e in v]


def _image_path(raw: dict[str, Any], legend: Path, where: str) -> Path:
    name = raw.get("image")
    if not isinstance(name, str) or not name:
        raise MapError(f"{where}: missing key 'image' (the image file, relative to the legend)")
    p = Path(name)
    if not p.is_absolute():
        p = legend.parent / p
    if not _is_file(p):
        raise MapError(f"{where}: image {name!r} not found (looked for {p})")
    return p


def _is_file(p: Path) -> bool:
    """Whether ``p`` is a regular file; False for names the OS refuses (NUL, too long)."""
    try:
        return p.is_file()
    except (OSError, ValueError):
        return False


def _read_image(p: Path, where: str) -> np.ndarray:
    """The image as RGB uint8 with the alpha channel applied (see ``read_rgba``)."""
    return read_rgba(p, where)[0]


def read_rgba(p: Path, where: str) -> tuple[np.ndarray, np.ndarray | None]:
    """RGB uint8 (H, W, 3) and, for an image with an alpha channel, the mask of its fully
    transparent pixels; MapError when it is too large, empty or not decodable."""
    import cv2

    try:
        data = np.fromfile(p, dtype=np.uint8)
    except OSError as exc:
        raise MapError(f"{where}: cannot read image {p.name!r}: {exc.strerror or exc}") from None
    size = png_size(data[:24].tobytes())
    if size is not None:
        check_image_size(size[0], size[1], p.name, where)
    try:
        with _quiet_stderr():  # libpng and libjpeg print their own complaints on fd 2
            img = cv2.imdecode(data, cv2.IMREAD_UNCHANGED) if data.size else None
    except cv2.error:
        img = None
    if img is None or img.size == 0:
        raise MapError(f"{where}: cannot read image {p.name!r} (not an image opencv can decode)")
    check_image_size(img.shape[1], img.shape[0], p.name, where)
    if img.dtype != np.uint8:  # 16-bit or float images: keep the top 8 bits of each channel
        scale = 255.0 / (65535.0 if img.dtype == np.uint16 else max(float(img.max()), 1.0))
        img = np.clip(img.astype(np.float32) * scale, 0, 255).astype(np.uint8)
    if img.ndim == 2 or img.shape[2] == 1:
        return np.ascontiguousarray(np.repeat(img.reshape(*img.shape[:2], 1), 3, axis=2)), None
    if img.shape[2] == 4:
        clear = img[:, :, 3] == 0
        rgb = np.ascontiguousarray(img[:, :, 2::-1])
        return rgb, clear if clear.any() else None
    return np.ascontiguousarray(img[:, :, ::-1]), None


@contextmanager
def _quiet_stderr() -> Iterator[None]:
    """Send file descriptor 2 to /dev/null inside the block (C libraries write there)."""
    try:
        saved = os.dup(2)
    except OSError:
        yield
        return
    try:
        with open(os.devnull, "wb") as null:
            os.dup2(null.fileno(), 2)
        yield
    finally:
        os.dup2(saved, 2)
        os.close(saved)


def png_size(head: bytes) -> tuple[int, int] | None:
    """(width, height) from a PNG's IHDR header (its first 24 bytes), None if not a PNG."""
    if len(head) < 24 or head[:8] != b"\x89PNG\r\n\x1a\n" or head[12:16] != b"IHDR":
        return None
    return int.from_bytes(head[16:20], "big"), int.from_bytes(head[20:24], "big")


def check_image_size(width: int, height: int, name: str, where: str) -> None:
    """MapError when a width × height image is empty or too large to label in memory."""
    if width < 1 or height < 1:
        raise MapError(f"{where}: image {name!r} is empty ({width} × {height} px)")
    pixels = width * height
    if pixels > MAX_PIXELS:
        raise MapError(
            f"{where}: image {name!r} is {width:,} × {height:,} px, more than the "
            f"{MAX_PIXELS:,} pixels a map may have; scale it down (a pixel of D/10 to D/2 is "
            "enough, docs/maps.md)"
        )
    need = pixels * BYTES_PER_PIXEL
    free = available_bytes()
    if need > free:
        raise MapError(
            f"{where}: image {name!r} ({width:,} × {height:,} px) needs about "
            f"{need / 2**30:.1f} GiB to load but only {free / 2**30:.1f} GiB of memory is "
            "available; scale it down"
        )
