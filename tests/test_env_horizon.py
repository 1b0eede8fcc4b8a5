"""The planned episode limit of a legend without ``max_steps`` (ltlsynth.env.horizon)."""

from __future__ import annotations

import json
import math
from dataclasses import replace

from learn_fixtures import (
    SPEC,
    make_map,
    reach_avoid_labels,
    reach_avoid_ldba,
    write_map_files,
)

from ltlsynth.cli.main import main
from ltlsynth.env.config import EnvConfig
from ltlsynth.env.horizon import FALLBACK, ROUND, plan_max_steps, with_planned_limit
from ltlsynth.env.maps import load_map


def test_a_legend_without_max_steps_says_so_and_keeps_the_plain_default(tmp_path, capsys):
    legend = write_map_files(tmp_path, reach_avoid_labels(), ("g", "u"), max_steps=None)
    lm = load_map(legend)
    assert not lm.max_steps_given and lm.max_steps == 1000
    assert main(["map", "stats", str(legend)]) == 0
    assert "max steps planned per mission" in capsys.readouterr().out
    given = load_map(write_map_files(tmp_path, reach_avoid_labels(), ("g", "u"), max_steps=70))
    assert given.max_steps_given and given.max_steps == 70


def test_the_plan_is_twice_the_planners_slowest_path_and_repeats_for_a_seed():
    lm = make_map(reach_avoid_labels(), ("g", "u"))
    plan = plan_max_steps(reach_avoid_ldba(), lm, seed=4)
    assert plan.arrived > 0.8 * plan.runs
    assert plan.max_steps == ROUND * math.ceil(2 * plan.slowest / ROUND)
    # from x ≤ 6 m to the goal at x ≥ 14 m at most 1.5 m a step, then K = 3 cycles and 20 steps
    assert plan.slowest >= math.ceil(8 / 1.5) + 3 + 20
    assert plan_max_steps(reach_avoid_ldba(), lm, seed=4) == plan


def test_a_mission_the_planner_cannot_complete_keeps_the_fallback():
    labels = reach_avoid_labels()
    labels[4:16, 12:20] = 2  # the goal walled in by u
    labels[6:14, 14:19] = 1
    plan = plan_max_steps(reach_avoid_ldba(), make_map(labels, ("g", "u")))
    assert plan.arrived == 0 and plan.max_steps == FALLBACK
    assert "from none of" in plan.describe("map.toml")


def test_a_limit_set_by_the_legend_or_the_settings_is_kept():
    ldba, lm = reach_avoid_ldba(), make_map(reach_avoid_labels(), ("g", "u"))
    assert with_planned_limit(ldba, lm, EnvConfig()) == (EnvConfig(), None)
    open_map = replace(lm, max_steps_given=False)
    assert with_planned_limit(ldba, open_map, EnvConfig(max_steps=90)) == (
        EnvConfig(max_steps=90),
        None,
    )
    planned_config, plan = with_planned_limit(ldba, open_map, EnvConfig())
    assert plan is not None and planned_config.max_steps == plan.max_steps


def test_synthesize_on_a_legend_without_max_steps_trains_and_records_the_plan(tmp_path, capsys):
    legend = write_map_files(tmp_path, reach_avoid_labels(), ("g", "u"), max_steps=None)
    spec = tmp_path / "reach.ltl"
    spec.write_text(SPEC)
    out = tmp_path / "run"
    args = ["synthesize", str(spec), "--map", str(legend), "--out", str(out), "--steps", "160"]
    rc = main([*args, "--num-envs", "8", "--hidden", "16,16", "--no-progress"])
    err = capsys.readouterr().err
    assert rc == 0, err
    assert "sets no max_steps: the episode limit is" in err
    info = json.loads((out / "run.json").read_text())
    plan = plan_max_steps(reach_avoid_ldba(), load_map(legend))
    assert info["env_config"]["max_steps"] == plan.max_steps != 1000
