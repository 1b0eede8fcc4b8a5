"""Labelled maps: pixel labels as drawn, colour tolerance edges, legend validation messages."""

from __future__ import annotations

import argparse
import os
import warnings
from pathlib import Path

import cv2
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ltlsynth.cli import map_cmd
from ltlsynth.env.maps import Binding, MapWarning, StartSpec, classify_pixels, load_map
from ltlsynth.errors import MapError

GOLDEN = Path(__file__).parent / "golden" / "env" / "legend_errors.txt"
RECTS = {  # name: (colour RGB, rows, cols) on a 40 × 60 image
    "a": ((200, 30, 30), slice(2, 10), slice(3, 20)),
    "b": ((30, 30, 200), slice(15, 40), slice(0, 7)),
    "c": ((30, 200, 30), slice(20, 31), slice(40, 60)),
}
BACKGROUND = (128, 128, 128)


def write_image(path: Path, rgb: np.ndarray) -> None:
    assert cv2.imwrite(str(path), np.ascontiguousarray(rgb[:, :, ::-1]))


def synthetic(folder: Path, legend_extra: str = "", labels: str | None = None) -> Path:
    """A 40 × 60 px image with three rectangles, 60 × 40 m, and its legend."""
    rgb = np.full((40, 60, 3), BACKGROUND, np.uint8)
    for colour, rows, cols in RECTS.values():
        rgb[rows, cols] = colour
    write_image(folder / "img.png", rgb)
    if labels is None:
        labels = "\n".join(
            f'{n} = {{ colour = "#{c[0]:02x}{c[1]:02x}{c[2]:02x}", tolerance = 5 }}'
            for n, (c, _, _) in RECTS.items()
        )
    text = (
        'image = "img.png"\nwidth = 60\nheight = 40\nstep_length = 1.5\nmax_steps = 50\n'
        f"{legend_extra}\n[labels]\n{labels}\n"
    )
    legend = folder / "map.toml"
    legend.write_text(text)
    return legend


def test_every_pixel_label_is_as_drawn(tmp_path: Path) -> None:
    lm = load_map(synthetic(tmp_path))
    expected = np.zeros((40, 60), np.int16)
    for k, (_, rows, cols) in enumerate(RECTS.values(), start=1):
        expected[rows, cols] = k
    assert lm.propositions == ("a", "b", "c")
    assert lm.labels.dtype == np.uint8  # one byte per pixel
    assert np.array_equal(lm.labels, expected)
    assert lm.pixel_counts() == {"": int((expected == 0).sum()), "a": 136, "b": 175, "c": 220}
    assert lm.start == StartSpec("random-safe") and lm.max_steps == 50
    assert (lm.width_m, lm.height_m, lm.step_length_m) == (60.0, 40.0, 1.5)


def test_pixel_rule_maps_positions_to_pixels(tmp_path: Path) -> None:
    lm = load_map(synthetic(tmp_path))  # 1 px = 1 m
    pts = np.array(
        [
            [3.0, 2.0],  # top-left corner of a: inside
            [2.999, 2.0],  # just left of a
            [19.999, 9.999],  # last pixel of a
            [20.0, 9.0],  # first column past a
            [60.0, 40.0],  # bottom-right corner belongs to the last pixel (row 39, col 59)
            [0.0, 39.5],  # b
            [59.0, 25.0],  # c
        ]
    )
    assert lm.label_at(pts).tolist() == [1, 0, 1, 0, 0, 2, 3]
    assert lm.label_at(pts.reshape(7, 1, 2)).shape == (7, 1)


def test_colour_tolerance_edges(tmp_path: Path) -> None:
    rgb = np.full((4, 4, 3), BACKGROUND, np.uint8)
    rgb[0, 0] = (100, 100, 100)
    rgb[0, 1] = (110, 100, 100)  # one channel exactly at the tolerance
    rgb[0, 2] = (111, 100, 100)  # one past it
    rgb[0, 3] = (90, 110, 90)  # all channels at the tolerance
    rgb[1, 0] = (200, 10, 10)  # second colour of a colour set
    write_image(tmp_path / "img.png", rgb)
    (tmp_path / "map.toml").write_text(
        'image = "img.png"\nwidth = 4\nheight = 4\nstep_length = 1\n[labels]\n'
        'x = { colours = ["#646464", "#c80a0a"], tolerance = 10 }\n'
    )
    lm = load_map(tmp_path / "map.toml")
    assert lm.labels[0].tolist() == [1, 1, 0, 1]
    assert lm.labels[1, 0] == 1 and lm.labels[2:].sum() == 0


def test_a_colour_listed_under_two_labels_gives_its_pixels_both(tmp_path: Path) -> None:
    labels = (  # a sample site (b's colour) that is also on the slope (s lists it too)
        'a = { colour = "#c81e1e" }\nb = { colour = "#1e1ec8" }\n'
        's = { colours = ["#1ec81e", "#1e1ec8"], tolerance = 3 }'
    )
    lm = load_map(synthetic(tmp_path, labels=labels))
    assert lm.classes == (
        frozenset(),
        frozenset("a"),
        frozenset("b"),
        frozenset("s"),
        frozenset(("b", "s")),
    )
    _, rows, cols = RECTS["b"]
    assert (lm.labels[rows, cols] == 4).all() and not (lm.labels == 2).any()
    assert lm.class_name(4) == "b & s" and lm.class_name(0) == ""
    assert lm.pixel_counts() == {"": 1869, "a": 136, "b": 0, "s": 220, "b & s": 175}
    assert lm.exclusive == ("a",)  # b and s hold together; a never beside another
    assert [lm.class_colours(k) for k in (1, 2, 3, 4)] == [
        [RECTS["a"][0]],
        [],
        [RECTS["c"][0]],
        [RECTS["b"][0]],
    ]
    plain = load_map(synthetic(tmp_path))
    assert plain.exclusive == ("a", "b", "c") and len(plain.classes) == 4


def test_a_mission_reads_both_labels_of_a_shared_colour(tmp_path: Path) -> None:
    from ltlsynth.cli.missions import load_mission
    from ltlsynth.env.product import ProductEnv, build_tables

    labels = 'b = { colour = "#1e1ec8" }\ns = { colours = ["#1ec81e", "#1e1ec8"] }'
    legend = synthetic(tmp_path, labels=labels)
    (tmp_path / "m.ltl").write_text("F(b & s)")  # unsatisfiable if b and s were exclusive
    mission = load_mission(tmp_path / "m.ltl", legend, 10_000)
    assert mission.ldba.alphabet.exclusive == frozenset()
    delta = build_tables(mission.ldba, mission.lmap.classes).delta
    ldba = mission.ldba
    accepting = set().union(*ldba.acceptance)
    assert [int(delta[ldba.initial, k]) in accepting for k in range(4)] == [0, 0, 0, 1]
    env = ProductEnv(ldba, mission.lmap, num_envs=2, seed=0)
    on_both, on_slope = [3.5, 20.5], [45.5, 25.5]  # b's rectangle; c's, the slope alone
    _, q = env.reset(starts=np.array([on_both, on_slope]))
    assert [int(x) in accepting for x in q] == [True, False]


PALETTE = [(200, 30, 30), (30, 30, 200), (30, 200, 30), (205, 35, 30), (128, 128, 128)]


@settings(max_examples=200, deadline=None)
@given(
    cells=st.lists(st.sampled_from(PALETTE), min_size=12, max_size=12),
    spec=st.lists(
        st.tuples(st.sets(st.sampled_from(PALETTE[:4]), min_size=1), st.sampled_from([0, 6])),
        min_size=1,
        max_size=3,
    ),
)
def test_each_pixel_carries_exactly_the_labels_that_match_it(cells, spec) -> None:
    """Either every pixel's class is the set of bindings matching it, each pair of them
    through a colour both list, or the legend is refused."""
    rgb = np.array(cells, np.uint8).reshape(3, 4, 3)
    bindings = tuple(
        Binding(f"p{i}", tuple(sorted(colours)), tol) for i, (colours, tol) in enumerate(spec)
    )

    def near(pixel, colour, tol) -> bool:
        return all(abs(int(a) - b) <= tol for a, b in zip(pixel, colour, strict=True))

    def shared(pixel, a: Binding, b: Binding) -> bool:
        tol = min(a.tolerance, b.tolerance)
        return any(near(pixel, c, tol) for c in a.colours if c in b.colours)

    matching = [
        [b for b in bindings if any(near(px, c, b.tolerance) for c in b.colours)]
        for px in rgb.reshape(-1, 3)
    ]
    unused = any(
        not any(near(px, c, b.tolerance) for px in rgb.reshape(-1, 3))
        for b in bindings
        for c in b.colours
    )
    clash = any(
        not shared(px, a, b)
        for px, found in zip(rgb.reshape(-1, 3), matching, strict=True)
        for i, a in enumerate(found)
        for b in found[i + 1 :]
    )
    if unused or clash:
        with pytest.raises(MapError):
            classify_pixels(rgb, bindings)
        return
    labels, classes = classify_pixels(rgb, bindings)
    assert classes[: len(bindings) + 1] == (frozenset(), *(frozenset((b.name,)) for b in bindings))
    assert len(set(classes)) == len(classes)
    for k, found in zip(labels.ravel(), matching, strict=True):
        assert classes[k] == {b.name for b in found}


def _legend_cases(tmp: Path) -> list[tuple[str, Path]]:
    """Broken legends, each with one problem."""
    cases: list[tuple[str, Path]] = []

    def case(name: str, text: str | None = None, **kw: str) -> None:
        folder = tmp / name
        folder.mkdir()
        legend = synthetic(folder, **kw)
        if text is not None:
            legend.write_text(text)
        cases.append((name, legend))

    base = 'image = "img.png"\nwidth = 60\nheight = 40\nstep_length = 1.5\n'
    good_labels = '[labels]\na = { colour = "#c81e1e" }\n'
    case("missing_image", 'image = "nope.png"\nwidth = 60\nheight = 40\nstep_length = 1\n')
    case("unreadable_image", base.replace("img.png", "bad.png") + good_labels)
    (tmp / "unreadable_image" / "bad.png").write_bytes(b"this is not a png")
    case("bad_toml", base + "[labels\n")
    case("unknown_key", base + "colour = 3\n" + good_labels)
    case("missing_width", base.replace("width = 60\n", "") + good_labels)
    case("bad_unit", base + 'unit = "mile"\n' + good_labels)
    case("negative_step", base.replace("1.5", "-1") + good_labels)
    case("no_labels", base)
    case("bad_colour", base + '[labels]\na = { colour = "red" }\n')
    case("both_colour_keys", base + '[labels]\na = { colour = "#c81e1e", colours = [] }\n')
    case("bad_tolerance", base + '[labels]\na = { colour = "#c81e1e", tolerance = 300 }\n')
    case("bad_name", base + '[labels]\nBad-Name = { colour = "#c81e1e" }\n')
    case("colour_on_no_pixel", labels='a = { colour = "#c81e1e" }\nz = { colour = "#010203" }')
    case(
        "overlapping_labels",
        labels='a = { colour = "#c81e1e", tolerance = 200 }\nb = { colour = "#1e1ec8" }',
    )
    case(  # a shares a's colour with b, but b's own colour lies within a's tolerance
        "overlap_through_another_colour",
        labels='a = { colour = "#c81e1e", tolerance = 200 }\n'
        'b = { colours = ["#c81e1e", "#1e1ec8"] }',
    )
    case("start_outside", legend_extra='[start]\nkind = "point"\nat = [61, 5]')
    case("start_bad_kind", legend_extra='[start]\nkind = "anywhere"')
    case("start_region_empty", legend_extra='[start]\nkind = "region"\nregion = [5, 5, 5, 9]')
    case("start_bad_at", legend_extra='[start]\nkind = "point"\nat = [1]')
    case("bad_max_steps", base + "max_steps = 0\n" + good_labels)
    return cases


def test_legend_errors_match_golden(tmp_path: Path) -> None:
    lines = []
    for name, legend in _legend_cases(tmp_path):
        with pytest.raises(MapError) as exc:
            load_map(legend)
        msg = str(exc.value).replace(str(legend.parent), "<dir>")
        assert "\n" not in msg
        lines.append(f"{name}: {msg}")
    with pytest.raises(MapError) as exc:
        load_map(tmp_path / "absent.toml")
    lines.append("absent_legend: " + str(exc.value).replace(str(tmp_path), "<dir>"))
    text = "\n".join(lines) + "\n"
    if os.environ.get("UPDATE_GOLDEN"):
        GOLDEN.parent.mkdir(parents=True, exist_ok=True)
        GOLDEN.write_text(text)
    assert text == GOLDEN.read_text()


def test_proposition_binding_checks(tmp_path: Path) -> None:
    lm = load_map(synthetic(tmp_path))
    with pytest.raises(MapError, match="the formula's proposition 'd' is bound by no label"):
        lm.check_propositions(["a", "d"])
    with pytest.warns(MapWarning, match="label 'c' is not used by the formula"):
        lm.check_propositions(["a", "b"])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        lm.check_propositions(["a", "b", "c"])


def test_shipped_maps_load_with_the_papers_sizes() -> None:
    root = Path(__file__).parents[1] / "specs" / "maps"
    melas = load_map(root / "melas.toml")
    assert (melas.width_m, melas.height_m, melas.step_length_m) == (456980.0, 322580.0, 2000.0)
    assert set(melas.propositions) == {"t1", "t2", "u"} and melas.start.kind == "random-safe"
    landings = np.array([(2, 2), (14, 165), (113, 199), (122, 113)], float) * 1000
    assert melas.label_at(landings).tolist() == [0, 0, 0, 0]
    vic = load_map(root / "victoria.toml")
    assert (vic.width_m, vic.height_m, vic.step_length_m) == (746.98, 530.12, 10.0)
    assert set(vic.propositions) == {f"t{k}" for k in range(1, 13)} | {"u"}
    assert vic.start.kind == "point"
    assert vic.propositions[int(vic.label_at(np.array(vic.start.point))) - 1] == "t1"


def run_map_cli(argv: list[str]) -> int:
    """``ltlsynth map ...`` through the subcommand's own parser (independent of other commands)."""
    parser = argparse.ArgumentParser(prog="ltlsynth")
    map_cmd.add_parser(parser.add_subparsers(dest="command", required=True))
    args = parser.parse_args(argv)
    return args.handler(args)


def test_cli_map_stats_and_show(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    legend = synthetic(tmp_path)
    assert run_map_cli(["map", "stats", str(legend)]) == 0
    out = capsys.readouterr().out
    assert "a" in out and "136" in out and "220" in out
    png = tmp_path / "show.png"
    assert run_map_cli(["map", "show", str(legend), "-o", str(png)]) == 0
    img = cv2.imread(str(png))
    assert img is not None and img.shape[0] >= 40 and img.shape[1] >= 60
    with pytest.raises(MapError, match="legend file not found"):
        run_map_cli(["map", "stats", str(tmp_path / "nope.toml")])


def test_victoria_bay_cuts_only_the_straight_line_from_t7_to_t8() -> None:
    vic = load_map(Path(__file__).parents[1] / "specs" / "maps" / "victoria.toml")
    u = vic.label_index("u")
    rows, cols = vic.shape
    centres = []
    for k in range(1, 13):
        r, c = np.nonzero(vic.labels == vic.label_index(f"t{k}"))
        centres.append(
            np.array(
                [(c.mean() + 0.5) * vic.width_m / cols, (r.mean() + 0.5) * vic.height_m / rows]
            )
        )
    crossing = []
    for k in range(11):
        line = centres[k] + np.linspace(0, 1, 400)[:, None] * (centres[k + 1] - centres[k])
        crossing.append(bool((vic.label_at(line) == u).any()))
    assert crossing == [k == 6 for k in range(11)]  # only t7 -> t8


def test_map_command_is_registered_in_the_cli(capsys: pytest.CaptureFixture[str]) -> None:
    from ltlsynth.cli.main import main

    assert main(["map", "stats", "no/such/legend.toml"]) == 1
    assert "ltlsynth: error: legend file not found" in capsys.readouterr().err
