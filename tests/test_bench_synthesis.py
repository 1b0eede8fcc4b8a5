"""bench/synthesis.py's throughput part runs against the learner's current API (its numbers are
the benchmark's business; here only that every row is there)."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

BENCH = Path(__file__).parents[1] / "bench" / "synthesis.py"


def test_the_throughput_table_has_a_row_per_module_count_beside_the_bare_loop(tmp_path):
    spec = importlib.util.spec_from_file_location("bench_synthesis", BENCH)
    assert spec is not None and spec.loader is not None
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    out = tmp_path / "synthesis.json"
    argv = ["--skip", "melas", "--skip", "victoria", "--throughput-seconds", "0.05"]
    assert bench.main([*argv, "--json", str(out), "--out", str(tmp_path)]) == 0
    rows = json.loads(out.read_text())["throughput"]["rows"]
    assert [r["modules"] for r in rows] == [1, 4, 14]
    assert all(r["grad_steps_per_s"] > 0 and r["fraction_of_bare"] > 0 for r in rows)
