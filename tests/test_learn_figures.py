"""The pictures of ``plot`` and ``render``: written images are opened and checked (size, not
blank), every key lies outside the data, a short or partial metrics.csv still draws, an empty
one is one error line, vector outputs are stable, and ``compile`` never loads matplotlib."""

from __future__ import annotations

import csv
import json
import subprocess
import sys
from pathlib import Path

import cv2
import numpy as np
import pytest
from cli_fuzz_helpers import assert_refused, run
from learn_fixtures import reach_avoid_labels, write_map_files

from ltlsynth.env.maps import load_map
from ltlsynth.learn.curves import curves_figure, read_metrics
from ltlsynth.learn.evaluate import Rollout
from ltlsynth.learn.figures import figure_style
from ltlsynth.learn.paths_figure import PATH_KEYS, paths_figure, plot_paths

COLUMNS = [
    "iteration", "env_steps", "episodes", "grad_steps", "success_rate", "fail_rate",
    "timeout_rate", "mean_return", "critic_loss_q0", "actor_loss_q0", "critic_loss_q1",
    "actor_loss_q1", "eval_success", "best_check", "wall_s",
]  # fmt: skip


def metrics_rows(n: int) -> list[dict[str, float]]:
    """``n`` rows of a run that learns: success climbs, the first greedy check at row 3."""
    rows = []
    for i in range(n):
        s = min(1.0, i / max(n - 1, 1))
        rows.append({
            "iteration": 50 * (i + 1), "env_steps": 12800 * (i + 1), "episodes": 300 * (i + 1),
            "grad_steps": 200 * i, "success_rate": s, "fail_rate": (1 - s) * 0.7,
            "timeout_rate": (1 - s) * 0.3, "mean_return": 10 * s - 1,
            "critic_loss_q0": 0.0 if i == 0 else 1e-3 / (i + 1),
            "actor_loss_q0": -0.1 * i, "critic_loss_q1": 0.0 if i == 0 else 1e-2 / (i + 1),
            "actor_loss_q1": -0.2 * i, "eval_success": float("nan") if i < 3 else s,
            "best_check": float("nan") if i < 3 else s, "wall_s": 4.0 * (i + 1),
        })  # fmt: skip
    return rows


def write_run(folder: Path, rows: list[dict[str, float]], columns=COLUMNS, until=0.9) -> Path:
    """A run folder with just a metrics.csv and a run.json (the map path is never read)."""
    folder.mkdir(parents=True, exist_ok=True)
    with (folder / "metrics.csv").open("w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=columns, extrasaction="ignore")
        writer.writeheader()
        writer.writerows(rows)
    info = {"map": "map.toml", "until": {"rate": until, "check": 0.5, "reached": False}}
    (folder / "run.json").write_text(json.dumps(info))
    return folder


def opened(path: Path) -> np.ndarray:
    """The written raster image, checked to be a real picture (not blank, not tiny)."""
    img = cv2.imread(str(path))
    assert img is not None, path
    h, w = img.shape[:2]
    assert w >= 800 and h >= 400, (w, h)
    assert img.std() > 20 and (img < 128).mean() > 0.005  # lines and text, not a white page
    return img


def assert_keys_outside(fig) -> None:
    """No legend of ``fig`` overlaps the data area of any of its axes."""
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    legends = [*fig.legends, *(ax.get_legend() for ax in fig.axes if ax.get_legend())]
    assert legends
    for legend in legends:
        box = legend.get_window_extent(renderer)
        for ax in fig.axes:
            assert not box.overlaps(ax.get_window_extent(renderer)), legend.get_texts()[0]


# ----- plot ---------------------------------------------------------------------------------
def test_plot_writes_readable_panels_with_the_keys_outside(tmp_path, capsys) -> None:
    run_dir = write_run(tmp_path / "run", metrics_rows(40))
    out = tmp_path / "curves.png"
    code, stdout, err = run(capsys, "plot", run_dir, "-o", out)
    assert code == 0 and err == "" and f"wrote {out}" in stdout
    img = opened(out)
    assert img.shape[0] > img.shape[1]  # four panels stacked
    with figure_style():
        fig = curves_figure(read_metrics(run_dir / "metrics.csv"), target=0.9)
    titles = [ax.get_title(loc="left") for ax in fig.axes]
    assert titles == [
        "Episode outcomes (last 100 episodes) and greedy checks",
        "Return (last 100 episodes)",
        "Critic loss per module",
        "Actor loss per module",
    ]
    outcomes = fig.axes[0]
    labels = [line.get_label() for line in outcomes.get_lines()]
    assert labels == ["success", "fail", "time-out", "greedy check", "best check (deployed)",
                      "--until 90%"]  # fmt: skip
    assert outcomes.get_ylim()[1] > 100 and outcomes.yaxis.get_major_formatter()(50, 0) == "50%"
    assert fig.axes[-1].get_xlabel() == "rover-steps (thousands)"
    assert fig.axes[-1].xaxis.get_major_formatter()(1500.0, 0) == "1,500"
    assert fig.axes[2].get_yscale() == "log"
    assert_keys_outside(fig)


@pytest.mark.parametrize(
    ("x", "label"), [("updates", "gradient steps (thousands)"), ("time", "wall time (s)")]
)
def test_plot_other_x_axes(tmp_path, x: str, label: str) -> None:
    with figure_style():
        fig = curves_figure(read_metrics(write_run(tmp_path, metrics_rows(5)) / "metrics.csv"), x=x)
    assert fig.axes[-1].get_xlabel() == label


def test_plot_over_time_adds_up_the_wall_time_of_resumes(tmp_path) -> None:
    rows = metrics_rows(6)
    for row, wall in zip(rows, [10.0, 20.0, 30.0, 5.0, 15.0, 200.0], strict=True):
        row["wall_s"] = wall  # resumed after the third row
    with figure_style():
        fig = curves_figure(read_metrics(write_run(tmp_path, rows) / "metrics.csv"), x="time")
    line = fig.axes[0].get_lines()[0]
    assert np.allclose(line.get_xdata() * 60, [10, 20, 30, 35, 45, 230])
    assert fig.axes[-1].get_xlabel() == "wall time (minutes)"


def test_the_window_named_in_the_titles_is_the_learner_s() -> None:
    from ltlsynth.learn.curves import WINDOW
    from ltlsynth.learn.modular_ddpg import RECENT

    assert WINDOW == RECENT


def test_plot_of_a_single_row_or_missing_columns_still_draws(tmp_path, capsys) -> None:
    one = write_run(tmp_path / "one", metrics_rows(1))
    code, _, err = run(capsys, "plot", one, "-o", tmp_path / "one.png")
    assert code == 0 and err == ""
    opened(tmp_path / "one.png")
    few = write_run(tmp_path / "few", metrics_rows(6), columns=["env_steps", "fail_rate"])
    code, _, err = run(capsys, "plot", few, "-o", tmp_path / "few.png")
    assert code == 0
    assert err.startswith("ltlsynth: warning: ") and "'success_rate', 'mean_return'" in err
    opened(tmp_path / "few.png")


@pytest.mark.parametrize("text", ["", ",".join(COLUMNS) + "\n"])
def test_plot_of_an_empty_metrics_csv_is_one_error_line(tmp_path, capsys, text: str) -> None:
    run_dir = write_run(tmp_path / "run", [])
    (run_dir / "metrics.csv").write_text(text)
    code, _, err = run(capsys, "plot", run_dir, "-o", tmp_path / "c.png")
    assert_refused(code, err, str(run_dir / "metrics.csv"), "no metrics rows yet")
    assert not (tmp_path / "c.png").exists()


def test_plot_over_time_needs_the_wall_time_column(tmp_path, capsys) -> None:
    run_dir = write_run(tmp_path / "run", metrics_rows(3), columns=COLUMNS[:-1])
    code, _, err = run(capsys, "plot", run_dir, "--x", "time", "-o", tmp_path / "c.png")
    assert_refused(code, err, "no 'wall_s' column")


def test_plot_vector_outputs_are_stable(tmp_path, capsys) -> None:
    run_dir = write_run(tmp_path / "run", metrics_rows(10))
    for ext, head in (("svg", b"<?xml"), ("pdf", b"%PDF")):
        a, b = tmp_path / f"a.{ext}", tmp_path / f"b.{ext}"
        assert run(capsys, "plot", run_dir, "-o", a)[0] == 0
        assert run(capsys, "plot", run_dir, "-o", b)[0] == 0
        assert a.read_bytes().startswith(head) and a.read_bytes() == b.read_bytes()


def test_plot_refuses_a_format_it_cannot_write(tmp_path, capsys) -> None:
    run_dir = write_run(tmp_path / "run", metrics_rows(3))
    code, _, err = run(capsys, "plot", run_dir, "-o", tmp_path / "c.bmp")
    assert_refused(code, err, "'.bmp'", ".png, .svg, .pdf")


# ----- render -------------------------------------------------------------------------------
def rollout_of(lmap, outcomes: list[int], steps: int = 12) -> Rollout:
    """Straight recorded paths across the map, one per outcome, in automaton states 0 then 1."""
    n = len(outcomes)
    t = np.linspace(0.0, 1.0, steps + 1)[:, None]
    y0 = np.linspace(2.0, lmap.height_m - 2.0, n)[None, :]
    positions = np.stack([1.0 + 17.0 * t * np.ones((1, n)), y0 + 0 * t], axis=-1)
    states = (t > 0.5).astype(np.int64) * np.ones((1, n), np.int64)
    return Rollout(
        np.array(outcomes), np.full(n, steps), np.array([3 * (o == 0) for o in outcomes]),
        positions, states,
    )  # fmt: skip


@pytest.fixture
def lmap(tmp_path):
    return load_map(write_map_files(tmp_path, reach_avoid_labels(), ("g", "u")))


@pytest.mark.parametrize("colour_by", ["outcome", "state"])
def test_render_picture_shows_the_map_in_its_unit_with_keys_outside(tmp_path, lmap, colour_by):
    res = rollout_of(lmap, [0, 1, 2])
    sinks = np.array([False, False, True])
    with figure_style():
        fig = paths_figure(lmap, res, sinks, colour_by=colour_by, title="run")
    (ax,) = fig.axes
    assert ax.get_xlabel() == "x (m)" and ax.get_ylabel() == "y (m)"
    assert ax.get_xlim() == (0.0, 20.0) and ax.get_ylim() == (20.0, 0.0)  # y grows downwards
    assert ax.get_title(loc="left") == "run: 3 paths, 1 success, 1 fail, 1 time-out"
    paths, classes = fig.legends
    texts = [t.get_text() for t in paths.get_texts()]
    assert texts[:4] == [
        "1: (1.0, 2.0) → success, 12 steps, 3 cycles",
        "2: (1.0, 10.0) → fail, 12 steps, 0 cycles",
        "3: (1.0, 18.0) → time-out, 12 steps, 0 cycles",
        "start",
    ]
    if colour_by == "state":
        assert texts[4:] == ["q0", "q1", "q2 (sink)"]
    assert [t.get_text() for t in classes.get_texts()] == ["g", "u"]
    assert_keys_outside(fig)
    out = plot_paths(tmp_path / f"{colour_by}.png", lmap, res, sinks, colour_by=colour_by)
    img = opened(out)
    assert img.shape[1] > img.shape[0]  # the key beside the square map


def test_render_picture_of_many_paths_counts_them_per_outcome(tmp_path, lmap) -> None:
    outcomes = [0, 1] * PATH_KEYS
    with figure_style():
        fig = paths_figure(lmap, rollout_of(lmap, outcomes), np.zeros(3, bool))
    texts = [t.get_text() for t in fig.legends[0].get_texts()]
    n = len(outcomes)
    assert texts == [f"success: {PATH_KEYS} of {n}", f"fail: {PATH_KEYS} of {n}",
                     f"time-out: 0 of {n}", "start"]  # fmt: skip
    out = plot_paths(tmp_path / "many.svg", lmap, rollout_of(lmap, outcomes), np.zeros(3, bool))
    assert out.read_bytes().startswith(b"<?xml")


def test_render_picture_without_the_map_image_paints_the_label_classes(tmp_path, lmap) -> None:
    (tmp_path / "map.png").unlink()
    out = plot_paths(tmp_path / "p.png", lmap, rollout_of(lmap, [0]), np.zeros(3, bool))
    opened(out)


def test_compile_does_not_load_matplotlib(tmp_path) -> None:
    code = (
        "import sys; from ltlsynth.cli.main import main; "
        f"rc = main(['compile', '-e', 'F a', '-o', {str(tmp_path / 'a.hoa')!r}]); "
        "assert rc == 0 and 'matplotlib' not in sys.modules, rc"
    )
    subprocess.run([sys.executable, "-c", code], check=True, cwd=Path(__file__).parents[1])
