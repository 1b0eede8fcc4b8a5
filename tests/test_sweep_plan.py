"""The sweep's plan without Ray: seed ranges, ``--set`` values checked against the config's
ranges, folder names that are a function of the combination, suite files, and the jobs."""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st

from ltlsynth.errors import ConfigError
from ltlsynth.learn.config import DDPGConfig
from ltlsynth.learn.config_ranges import SEED_MAX
from ltlsynth.learn.sweep_plan import (
    MAX_NAME,
    MAX_RUNS,
    Cell,
    Setting,
    folder_name,
    load_suite,
    parse_seeds,
    parse_setting,
    plan,
)

CELL = Cell("ra", Path("/m/ra.ltl"), Path("/m/map.toml"))


@pytest.mark.parametrize(
    ("text", "seeds"),
    [
        ("0-9", tuple(range(10))),
        ("0,3,5", (0, 3, 5)),
        ("5,0-2, 7 ", (0, 1, 2, 5, 7)),
        ("3-3", (3,)),
        ("2,2,1-2", (1, 2)),
        (f"{SEED_MAX}", (SEED_MAX,)),
    ],
)
def test_seeds_are_ranges_and_lists_sorted_and_distinct(text: str, seeds: tuple[int, ...]) -> None:
    assert parse_seeds(text) == seeds


@pytest.mark.parametrize(
    ("text", "needle"),
    [
        ("", "expected seeds like 0-9"),
        ("a", "bad part 'a'"),
        ("1,,2", "bad part ''"),
        ("-1", "bad part '-1'"),
        ("1-", "bad part '1-'"),
        ("1.5", "bad part '1.5'"),
        ("9-3", "the range 9-3 runs backwards"),
        (f"{SEED_MAX + 1}", "seeds lie in 0..4294967295"),
        ("0-99999", f"more than {MAX_RUNS:,} seeds"),
        ("²", "bad part"),
        ("9" * 40, "bad part"),
    ],
)
def test_bad_seeds_name_the_option_and_the_part(text: str, needle: str) -> None:
    with pytest.raises(ConfigError, match="--seeds") as exc:
        parse_seeds(text)
    assert needle in str(exc.value)


def test_set_values_take_the_field_type() -> None:
    assert parse_setting("gamma=0.99, 0.995") == Setting("gamma", (0.99, 0.995))
    assert parse_setting("n_step=1,5,5") == Setting("n_step", (1, 5))
    assert parse_setting("hidden=64x64,32") == Setting("hidden", ((64, 64), (32,)))
    assert parse_setting("swa=true,False") == Setting("swa", (True, False))
    assert parse_setting("noise=ou,heading") == Setting("noise", ("ou", "heading"))
    assert parse_setting("actor_lr=1e-4") == Setting("actor_lr", (1e-4,))


@pytest.mark.parametrize(
    ("text", "needle"),
    [
        ("gamma", "expected KEY=V1,V2"),
        ("=1", "expected KEY=V1,V2"),
        ("nope=1", "unknown config key; valid keys: algo, hidden"),
        ("seed=1,2", "--seeds"),
        ("gamma=2", "gamma must be in (0, 1] or -1 (auto), got 2.0"),
        ("gamma=0.9,nan", "gamma must be"),
        ("n_step=0", "n_step must be in [1, 10000], got 0"),
        ("n_step=1.5", "--set n_step=1.5: expected an integer"),
        ("swa=yes", "expected true or false"),
        ("hidden=64,0", "hidden needs 1 to 16 widths"),
        ("hidden=64xx", "expected widths like 64x64"),
        ("noise=", "expected a word"),
        ("noise=pink", "noise must be 'ou', 'gaussian' or 'heading'"),
        ("batch_size=" + "9" * 5000, "expected an integer"),
    ],
)
def test_a_bad_set_option_is_one_line_naming_it(text: str, needle: str) -> None:
    with pytest.raises(ConfigError) as exc:
        parse_setting(text)
    message = str(exc.value)
    assert message.startswith("--set") and "\n" not in message
    assert needle in message


def test_a_value_valid_alone_is_checked_again_with_the_others_of_its_combination() -> None:
    settings = [parse_setting("buffer_size=64,1000"), parse_setting("batch_size=128")]
    with pytest.raises(ConfigError, match=r"--set buffer_size=64 batch_size=128 \(ra\): buffer"):
        plan([CELL], settings, (0,))


def test_a_key_set_twice_is_refused() -> None:
    settings = [parse_setting("gamma=0.9"), parse_setting("gamma=0.99")]
    with pytest.raises(ConfigError, match="--set gamma: given twice"):
        plan([CELL], settings, (0,))


def test_the_plan_is_cells_by_settings_by_seeds_with_groups_over_seeds() -> None:
    other = Cell("seq", Path("/m/seq.ltl"), Path("/m/map.toml"))
    settings = [parse_setting("gamma=0.9,0.99"), parse_setting("hidden=32x32")]
    jobs = plan([CELL, other], settings, (0, 4))
    assert [j.name for j in jobs[:4]] == [
        "ra-gamma=0.9-hidden=32x32-s0",
        "ra-gamma=0.9-hidden=32x32-s4",
        "ra-gamma=0.99-hidden=32x32-s0",
        "ra-gamma=0.99-hidden=32x32-s4",
    ]
    assert len(jobs) == 8 and len({j.name for j in jobs}) == 8
    assert {j.group for j in jobs[:2]} == {"ra-gamma=0.9-hidden=32x32"}
    assert jobs[1].config == DDPGConfig(gamma=0.9, hidden=(32, 32), seed=4)


def test_without_settings_a_folder_is_cell_and_seed_as_bench_suite_named_them() -> None:
    assert [j.name for j in plan([CELL], [], (0, 1))] == ["ra-s0", "ra-s1"]


def test_a_cell_config_file_and_a_base_go_under_the_settings(tmp_path: Path) -> None:
    config = tmp_path / "c.toml"
    config.write_text("n_step = 7\ngamma = 0.5\n")
    cell = Cell("ra", CELL.spec, CELL.map, config)
    (job,) = plan([cell], [parse_setting("gamma=0.9")], (2,), DDPGConfig(batch_size=64))
    assert (job.config.n_step, job.config.gamma, job.config.batch_size) == (7, 0.9, 64)


def test_too_many_combinations_are_refused_before_any_is_built() -> None:
    settings = [parse_setting("n_step=" + ",".join(map(str, range(1, 201))))]
    with pytest.raises(ConfigError, match="would run 20,000 trainings"):
        plan([CELL], settings, tuple(range(100)))


@given(
    st.lists(
        st.tuples(
            st.sampled_from(["gamma", "tau", "n_step", "hidden", "noise", "swa"]),
            st.integers(0, 3),
        ),
        unique_by=lambda t: t[0],
        max_size=4,
    ),
    st.integers(0, SEED_MAX),
)
def test_folder_names_are_safe_short_and_differ_for_different_combinations(
    picks: list[tuple[str, int]], seed: int
) -> None:
    choices = {
        "gamma": [0.9, 0.99, 0.999, 1.0],
        "tau": [0.005, 0.01, 1e-05, 0.5],
        "n_step": [1, 5, 20, 100],
        "hidden": [(64, 64), (32,), (400, 400), (8, 8, 8)],
        "noise": ["ou", "gaussian", "heading", "ou"],
        "swa": [True, False, True, False],
    }
    settings = [(k, choices[k][i]) for k, i in picks]
    name = folder_name("cell", settings, seed)
    assert name == folder_name("cell", settings, seed)  # deterministic
    assert len(name) <= MAX_NAME + 20
    assert all(c.isalnum() or c in "._=-" for c in name)
    changed = [(k, choices[k][(i + 1) % 4]) for k, i in picks if k not in ("noise", "swa")]
    if changed:
        assert folder_name("cell", changed, seed) != folder_name(
            "cell", [(k, choices[k][i]) for k, i in picks if k not in ("noise", "swa")], seed
        )
    assert folder_name("cell", settings, seed + 1) != name


def test_a_long_combination_is_named_by_a_digest() -> None:
    settings = [(f"key_{i}", 0.123456789) for i in range(10)]
    name = folder_name("cell", settings, 3)
    assert name.startswith("cell-") and name.endswith("-s3") and len(name) < 30
    assert name != folder_name("cell", settings[:-1], 3)


def test_a_suite_file_gives_its_cells_with_paths_from_the_base(tmp_path: Path) -> None:
    suite = tmp_path / "s.toml"
    suite.write_text(
        'config = "base.toml"\ncells = [\n'
        '  { name = "a", spec = "specs/a.ltl", map = "m/a.toml" },\n'
        '  { name = "b.2", spec = "specs/b.ltl", map = "m/b.toml", config = "own.toml" },\n]\n'
    )
    a, b = load_suite(suite, base=tmp_path)
    assert a == Cell("a", tmp_path / "specs/a.ltl", tmp_path / "m/a.toml", tmp_path / "base.toml")
    assert b.name == "b.2" and b.config == tmp_path / "own.toml"


@pytest.mark.parametrize(
    ("text", "needle"),
    [
        ("cells = [", "invalid TOML"),
        ("x = 1", "a suite lists its cells"),
        ('cells = [{ name = "a", spec = "s" }]', "every cell needs a name, a spec and a map"),
        ('cells = [{ name = "a b", spec = "s", map = "m" }]', "cell 'a b': a name needs"),
        (
            'cells = [{ name = "a", spec = "s", map = "m" }, '
            '{ name = "a", spec = "t", map = "m" }]',
            "cell names must differ; twice: a",
        ),
    ],
)
def test_a_bad_suite_is_one_line_naming_the_file(tmp_path: Path, text: str, needle: str) -> None:
    suite = tmp_path / "s.toml"
    suite.write_text(text)
    with pytest.raises(ConfigError) as exc:
        load_suite(suite)
    assert str(exc.value).startswith(str(suite)) and needle in str(exc.value)
    assert "\n" not in str(exc.value)


def test_a_missing_suite_is_named(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match="no such suite file"):
        load_suite(tmp_path / "none.toml")
