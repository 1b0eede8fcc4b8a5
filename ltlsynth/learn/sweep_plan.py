"""The plan of a sweep: which trainings it runs (cells × ``--set`` values × seeds) and the run
folder each one writes, parsed from the command line with one-line errors naming the option.

Engine-independent and torch-free: ``ltlsynth sweep`` hands the jobs to Ray, ``bench/sweep.py``
also runs them one after another. A folder name is a function of the combination alone
(``CELL[-KEY=VALUE…]-sSEED``), so a sweep restarted with the same ``--out`` finds its runs again.
"""

from __future__ import annotations

import dataclasses
import hashlib
import itertools
import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, get_type_hints

from ltlsynth.env.config import EnvConfig
from ltlsynth.errors import ConfigError
from ltlsynth.learn.config import DDPGConfig, load_settings
from ltlsynth.learn.config_ranges import DDPG_RANGES, SEED_MAX
from ltlsynth.settings import read_toml

__all__ = [
    "MAX_RUNS",
    "Cell",
    "Job",
    "RunOptions",
    "Setting",
    "check_name",
    "folder_name",
    "format_value",
    "load_suite",
    "parse_seeds",
    "parse_setting",
    "plan",
]

MAX_RUNS = 10_000
"""Most trainings one sweep plans (a typo like ``--seeds 0-99999`` is refused, not queued)."""
MAX_NAME = 120
"""Longest readable folder name; a longer combination is named by a digest instead."""
_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9._-]*\Z")
_SEEDS = re.compile(r"\s*(\d{1,12})\s*(?:-\s*(\d{1,12})\s*)?\Z", re.ASCII)
_HINTS = get_type_hints(DDPGConfig)


@dataclass(frozen=True)
class Cell:
    """A mission on a map, with the settings file its runs start from (None: the defaults)."""

    name: str
    spec: Path
    map: Path
    config: Path | None = None


@dataclass(frozen=True)
class Setting:
    """One ``--set KEY=V1,V2`` option: a DDPGConfig field and the values it takes."""

    key: str
    values: tuple[Any, ...]


@dataclass(frozen=True)
class RunOptions:
    """What every run of a sweep shares: the budget (total episodes or rover-steps, or training
    seconds), the stopping and reporting rates, the evaluation's grid size, the state cap."""

    episodes: int | None
    steps: int | None
    seconds: float | None
    until: float | None
    target: float | None
    grid_size: int
    max_states: int


@dataclass(frozen=True)
class Job:
    """One training of the sweep: its cell, the ``--set`` values, the seed, the full config,
    its run folder's name and its group (the same settings with other seeds), and the
    environment's settings (a cell's config file may hold an ``[env]`` table)."""

    cell: Cell
    settings: tuple[tuple[str, Any], ...]
    seed: int
    config: DDPGConfig
    name: str
    group: str
    env_config: EnvConfig = dataclasses.field(default_factory=EnvConfig)


def check_name(name: str, what: str) -> str:
    """``name`` when it can name a folder (letters, digits, '.', '_', '-'); ConfigError else."""
    if not _NAME.match(name) or len(name) > MAX_NAME:
        raise ConfigError(
            f"{what} {name[:60]!r}: a name needs letters, digits, '.', '_' or '-' "
            f"(at most {MAX_NAME} characters)"
        )
    return name


def parse_seeds(text: str, option: str = "--seeds") -> tuple[int, ...]:
    """'0-9', '0,3,5' or a mix like '0-2,7' → the sorted distinct seeds; ConfigError naming
    ``option`` for a malformed part, a reversed range, a seed out of 0..2**32-1 or too many."""
    seeds: set[int] = set()
    for part in text.split(","):
        m = _SEEDS.match(part)
        if not m:
            raise ConfigError(
                f"{option} {text[:60]!r}: expected seeds like 0-9 or 0,3,5 (bad part "
                f"{part.strip()[:20]!r})"
            )
        a = int(m.group(1))
        b = int(m.group(2) or a)
        if b < a:
            raise ConfigError(f"{option} {text[:60]!r}: the range {a}-{b} runs backwards")
        if b > SEED_MAX:
            raise ConfigError(f"{option}: seeds lie in 0..{SEED_MAX} (2**32 - 1), got {b}")
        if b - a + 1 + len(seeds) > MAX_RUNS:
            raise ConfigError(f"{option} {text[:60]!r}: more than {MAX_RUNS:,} seeds")
        seeds.update(range(a, b + 1))
    return tuple(sorted(seeds))


def _value(key: str, text: str) -> Any:
    """One ``--set`` value as the field's type (widths of ``hidden`` joined by 'x')."""
    typ = _HINTS[key]
    t = text.strip()
    try:
        if typ is bool:
            if t.lower() not in ("true", "false"):
                raise ValueError
            return t.lower() == "true"
        if typ is int:
            return int(t)
        if typ is float:
            return float(t)
        if typ is str:
            if not t:
                raise ValueError
            return t
        widths = tuple(int(w) for w in t.split("x"))
        if len(widths) > 64:
            raise ValueError
        return widths
    except (ValueError, OverflowError):
        kind = {bool: "true or false", int: "an integer", float: "a number", str: "a word"}
        expected = kind.get(typ, "widths like 64x64")
        raise ConfigError(f"--set {key}={t[:40]}: expected {expected}") from None


def _check_alone(key: str, value: Any, shown: str) -> None:
    """ConfigError unless ``value`` is valid for ``key`` on its own: a number in the field's range
    (``DDPG_RANGES``), a word or widths the field accepts. Checks between fields (buffer_size
    and batch_size) wait for the whole combination (``plan``)."""
    rng = DDPG_RANGES.get(key)
    if isinstance(value, int | float) and not isinstance(value, bool) and rng is not None:
        if not rng.contains(value):
            raise ConfigError(f"{shown}: {key} must be {rng.describe()}, got {value!r}")
        return
    try:
        DDPGConfig().replace(**{key: value})
    except ConfigError as exc:
        raise ConfigError(f"{shown}: {exc}") from None


def parse_setting(text: str) -> Setting:
    """'gamma=0.99,0.995' → Setting('gamma', (0.99, 0.995)); each value is checked alone against
    the field's range (``ltlsynth.learn.config_ranges``); ConfigError naming the key or value."""
    key, sep, rest = text.partition("=")
    key = key.strip()
    if not sep or not key:
        raise ConfigError(f"--set {text[:60]!r}: expected KEY=V1,V2 (a DDPGConfig field)")
    if key == "seed":
        raise ConfigError("--set seed: give the seeds with --seeds (e.g. --seeds 0-9)")
    if key not in _HINTS:
        valid = ", ".join(f.name for f in dataclasses.fields(DDPGConfig) if f.name != "seed")
        raise ConfigError(f"--set {key[:40]!r}: unknown config key; valid keys: {valid}")
    values: list[Any] = []
    for part in rest.split(","):
        value = _value(key, part)
        _check_alone(key, value, f"--set {key}={part.strip()[:40]}")
        if value not in values:
            values.append(value)
    return Setting(key, tuple(values))


def format_value(value: Any) -> str:
    """A setting's value as folder names show it: 64x64, 0.001, true."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, tuple):
        return "x".join(map(str, value))
    return repr(value) if isinstance(value, float) else str(value)


def folder_name(cell: str, settings: Sequence[tuple[str, Any]], seed: int | None) -> str:
    """``CELL-KEY=VALUE…-sSEED`` (seed None: the group's name, without it); a name longer than
    MAX_NAME becomes ``CELL-<digest of the settings>``."""
    group = cell + "".join(f"-{k}={format_value(v)}" for k, v in settings)
    if len(group) > MAX_NAME:
        digest = hashlib.sha256(group.encode()).hexdigest()[:12]
        group = f"{cell}-{digest}"
    return group if seed is None else f"{group}-s{seed}"


def load_suite(path: Path, base: Path | None = None) -> list[Cell]:
    """The cells of a suite file (``[[cells]]`` or ``cells = [...]`` of name, spec, map and an
    optional config; a top-level ``config`` for every cell); relative paths are taken from
    ``base`` (default: the current folder). ConfigError naming the file otherwise."""
    base = base or Path.cwd()
    raw = read_toml(path, "suite file")
    entries = raw.get("cells")
    if not isinstance(entries, list) or not entries:
        raise ConfigError(f"{path}: a suite lists its cells as cells = [{{ name, spec, map }}, …]")
    default = raw.get("config")
    cells: list[Cell] = []
    for entry in entries:
        if not isinstance(entry, dict) or {"name", "spec", "map"} - entry.keys():
            raise ConfigError(f"{path}: every cell needs a name, a spec and a map: {entry!r}"[:200])
        config = entry.get("config", default)
        cells.append(
            Cell(
                check_name(str(entry["name"]), f"{path}: cell"),
                base / str(entry["spec"]),
                base / str(entry["map"]),
                None if config is None else base / str(config),
            )
        )
    names = [c.name for c in cells]
    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:
        raise ConfigError(f"{path}: cell names must differ; twice: {', '.join(twice)}")
    return cells


def plan(
    cells: Sequence[Cell],
    settings: Sequence[Setting],
    seeds: Sequence[int],
    base: DDPGConfig | None = None,
) -> list[Job]:
    """Every combination of cell, setting values and seed, as jobs in that order. A cell's
    config file goes over ``base`` (default: the defaults); ConfigError naming the file or the
    ``--set`` values where a combination is not a valid config."""
    keys = [s.key for s in settings]
    twice = sorted({k for k in keys if keys.count(k) > 1})
    if twice:
        raise ConfigError(f"--set {twice[0]}: given twice; list its values once: KEY=V1,V2")
    grid = list(itertools.product(*(s.values for s in settings)))
    total = len(cells) * len(grid) * len(seeds)
    if total > MAX_RUNS:
        raise ConfigError(f"the sweep would run {total:,} trainings, more than {MAX_RUNS:,}")
    jobs: list[Job] = []
    for cell in cells:
        start, env = base or DDPGConfig(), EnvConfig()
        if cell.config is not None:
            start, env = load_settings(cell.config, start)
        for values in grid:
            chosen = tuple(zip(keys, values, strict=True))
            try:
                config = start.replace(**dict(chosen))
            except ConfigError as exc:
                shown = " ".join(f"{k}={format_value(v)}" for k, v in chosen)
                raise ConfigError(f"--set {shown} ({cell.name}): {exc}") from None
            group = folder_name(cell.name, chosen, None)
            for seed in seeds:
                jobs.append(
                    Job(
                        cell,
                        chosen,
                        seed,
                        config.replace(seed=seed),
                        folder_name(cell.name, chosen, seed),
                        group,
                        env,
                    )
                )
    return jobs
