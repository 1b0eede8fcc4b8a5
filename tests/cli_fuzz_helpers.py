"""Helpers of the CLI fuzz tests: run ``main(argv)`` in-process, check that a refusal is one clean
line, snapshot files to prove nothing that existed was changed, and write TOML values."""

from __future__ import annotations

import json
import math
import re
from pathlib import Path
from typing import Any

import pytest
from hypothesis import HealthCheck, settings

from ltlsynth.cli.main import main

FUZZ = settings(
    max_examples=25,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)
"""Hypothesis settings of the fuzz tests: deterministic and a few seconds per test."""


def run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    """(exit code, stdout, stderr) of ``ltlsynth ARGV`` run in-process."""
    capsys.readouterr()
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def assert_refused(code: int, err: str, *needles: str) -> None:
    """Exit 1 and stderr exactly one ``ltlsynth: error:`` line containing every needle."""
    lines = err.splitlines()
    assert code == 1, (code, err)
    assert len(lines) == 1 and lines[0].startswith("ltlsynth: error: "), err
    for needle in needles:
        assert needle in lines[0], (needle, err)


def assert_clean(code: int, err: str, allowed: tuple[int, ...] = (0, 1)) -> None:
    """An accepted or refused input, never an internal error: exit 0 (stderr only warning lines)
    or exit 1 (stderr one error line, after any warning lines)."""
    assert code in allowed, (code, err)
    lines = err.splitlines()
    assert all(line.startswith("ltlsynth: ") for line in lines), err
    if code == 1:
        assert len([x for x in lines if x.startswith("ltlsynth: error: ")]) == 1, err
        assert lines[-1].startswith("ltlsynth: error: "), err
    elif code == 0:
        assert all(line.startswith("ltlsynth: warning: ") for line in lines), err


def snapshot(folder: Path) -> dict[str, bytes]:
    """Every file under ``folder`` (relative path → bytes)."""
    return {str(p.relative_to(folder)): p.read_bytes() for p in folder.rglob("*") if p.is_file()}


def assert_unchanged(before: dict[str, bytes], folder: Path) -> None:
    """Every file of ``before`` is still there with the same bytes, and no temp file is left."""
    after = snapshot(folder)
    for name, data in before.items():
        assert after.get(name) == data, f"{name} changed"
    assert not [n for n in after if n.endswith(".tmp")], after.keys()


_BARE = re.compile(r"[A-Za-z0-9_-]+\Z")


def toml_key(key: str) -> str:
    """A TOML key, bare where it can be."""
    return key if _BARE.match(key) else json.dumps(key)


def toml_value(v: Any) -> str:
    """A TOML inline value for bools, ints, floats (nan, inf), strings, lists and tables."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{toml_key(k)} = {toml_value(x)}" for k, x in v.items()) + "}"
    raise TypeError(type(v))


def toml_doc(table: dict[str, Any]) -> str:
    """A TOML document of top-level ``key = value`` lines."""
    return "".join(f"{toml_key(k)} = {toml_value(v)}\n" for k, v in table.items())
