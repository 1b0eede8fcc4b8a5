"""``ltlsynth bound`` end to end on a small legend: the run folder it writes is a table policy that
``evaluate`` (which then prints the ceiling beside the success) and ``render`` accept; bad input
is one line and exit 1; bench/suite.py's ceiling column."""

from __future__ import annotations

import argparse
import importlib.util
import json
import shutil
import stat
import sys
from pathlib import Path

import pytest
from learn_fixtures import reach_avoid_labels, train_reach_avoid, write_map_files

from ltlsynth.cli.main import main
from ltlsynth.env.config import EnvConfig
from ltlsynth.learn.ceiling import cached_values
from ltlsynth.learn.checkpoint import RunDir

ROOT = Path(__file__).parents[1]


@pytest.fixture(scope="module")
def bound_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path, Path]:
    """(spec, legend, run folder) of ``ltlsynth bound`` on the reach-avoid test map."""
    folder = tmp_path_factory.mktemp("bound")
    legend = write_map_files(folder, reach_avoid_labels(), ("g", "u"), max_steps=80)
    spec = folder / "reach_avoid.ltl"
    spec.write_text("F g & G !u\n")
    out = folder / "run"
    assert main(["bound", str(spec), "--map", str(legend), "--out", str(out)]) == 0
    return spec, legend, out


def test_bound_writes_a_table_policy_run_folder_with_the_ceilings(bound_run, capsys) -> None:
    _, _, out = bound_run
    info = json.loads((out / "bound.json").read_text())
    assert set(info["ceilings"]) == {"grid", "random:20000"}
    assert 0.9 < info["ceilings"]["grid"]["ceiling"] <= 1.0  # round the wall: little risk
    assert json.loads((out / "run.json").read_text())["policy"] == "table"
    assert (out / "policy.npz").is_file() and (out / "bound.png").is_file()


def test_evaluate_and_render_roll_the_table_out_beside_its_ceiling(bound_run, capsys) -> None:
    _, _, out = bound_run
    assert main(["evaluate", str(out), "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    ceiling = json.loads((out / "bound.json").read_text())["ceilings"]["grid"]["ceiling"]
    assert result["ceiling"] == pytest.approx(ceiling)
    assert result["success_rate"] == pytest.approx(ceiling, abs=0.05)
    assert result["ratio"] == pytest.approx(result["success_rate"] / ceiling)
    png = out / "paths.png"
    assert main(["render", str(out), "-o", str(png), "--start", "2,10"]) == 0
    assert png.is_file()


def test_evaluate_ceiling_computes_and_caches_it_in_a_learnt_run(bound_run, tmp_path, capsys):
    _, legend, bound = bound_run
    run = tmp_path / "learnt"
    train_reach_avoid(legend, run, 240)
    assert main(["evaluate", str(run), "--json"]) == 0
    assert "ceiling" not in json.loads(capsys.readouterr().out)  # not computed by default
    assert main(["evaluate", str(run), "--ceiling", "--json"]) == 0
    first = json.loads(capsys.readouterr().out)
    ceiling = json.loads((bound / "bound.json").read_text())["ceilings"]["grid"]["ceiling"]
    assert first["ceiling"] == pytest.approx(ceiling)  # same map, same starts, same DP
    assert (run / "bound.npz").is_file()
    assert main(["evaluate", str(run), "--json"]) == 0  # now from the cache, without the flag
    assert json.loads(capsys.readouterr().out)["ceiling"] == first["ceiling"]


def test_a_value_table_of_another_objective_is_not_reused(bound_run, tmp_path) -> None:
    _, legend, bound = bound_run
    run = RunDir(tmp_path / "old")
    run.root.mkdir()
    shutil.copy(bound / "bound.npz", run.bound_values)
    info = json.loads((bound / "bound.json").read_text())
    config = EnvConfig(**info["env_config"])
    run.bound_info.write_text(json.dumps(info))
    assert cached_values(run, legend, config) is not None
    del info["objective"]  # a table of the almost-sure region, before the success rule
    run.bound_info.write_text(json.dumps(info))
    assert cached_values(run, legend, config) is None


def test_bound_on_a_missing_map_is_one_line_and_exit_1(bound_run, capsys) -> None:
    spec, _, out = bound_run
    assert main(["bound", str(spec), "--map", str(out / "nope.toml")]) == 1
    err = capsys.readouterr().err.strip()
    assert err.startswith("ltlsynth: error:") and "nope.toml" in err and "\n" not in err


def test_the_suite_table_has_the_ceiling_of_each_cell(bound_run, tmp_path) -> None:
    spec, legend, _ = bound_run
    load = importlib.util.spec_from_file_location("bench_suite", ROOT / "bench" / "suite.py")
    assert load is not None and load.loader is not None
    suite = importlib.util.module_from_spec(load)
    sys.modules["bench_suite"] = suite  # its dataclasses look their module up
    load.loader.exec_module(suite)
    wrapper = tmp_path / "ltlsynth"  # the suite calls an ltlsynth executable
    wrapper.write_text(
        f'#!/bin/sh\nPYTHONPATH={ROOT} exec {sys.executable} -m ltlsynth.cli.main "$@"\n'
    )
    wrapper.chmod(wrapper.stat().st_mode | stat.S_IEXEC)
    args = argparse.Namespace(
        ltlsynth=wrapper, out=tmp_path / "suite", grid_size=None, fresh=False, timeout=600
    )
    cell = suite.Cell("ra", str(spec), str(legend), None)
    got = suite.cell_ceiling(cell, args)
    assert 0.9 < got["ceiling"] <= 1.0, got
    assert suite.cell_ceiling(cell, args) == got  # the second time from bound.json
    cached = suite.bound_dir(cell, args) / "bound.json"
    info = json.loads(cached.read_text())
    cached.write_text(json.dumps({**info, "objective": "almost-sure-region"}))
    assert suite.cell_ceiling(cell, args)["wall_s"] != got["wall_s"]  # another objective: anew
    assert json.loads(cached.read_text())["objective"] == info["objective"]
    run = {"cell": "ra", "seed": 0, "status": "ok", "success_rate": got["ceiling"] / 2}
    run |= {"fail_rate": 0.5, "timeout_rate": 0.0, "target": {"reached": False}}
    row = suite.table([cell], {"ra": [run]}, "95%", {"ra": got}).splitlines()[-1]
    assert f"| {got['ceiling']:.1%} | 50.0% |" in row
    assert got["wall_s"] >= 0
