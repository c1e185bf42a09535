"""One scenario, one plan: the library, `coordspace plan`, `report` and `demo` agree."""

from __future__ import annotations

import json

import pytest
import yaml

import coordspace as cs
from coordspace.cli import main
from coordspace.io import demo_scenario_path

SETTINGS = {"curve": "s1**2", "method": "reachability", "gridpoints": 300,
            "start_speed": 0.4, "end_speed": 0.2}


@pytest.fixture(scope="module")
def scenario_file(tmp_path_factory):
    data = yaml.safe_load(demo_scenario_path().read_text())
    data["coordination"] = dict(SETTINGS)
    path = tmp_path_factory.mktemp("entry") / "settings.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def test_every_setting_is_honoured_by_the_library(scenario_file):
    outcome = cs.plan_scenario(cs.load_scenario(scenario_file))
    tr = outcome.trajectory
    assert tr.method == "reachability" and len(tr.t) == SETTINGS["gridpoints"]
    assert tr.knots.dsigma[0] == pytest.approx(SETTINGS["start_speed"], rel=1e-9)
    assert tr.knots.dsigma[-1] == pytest.approx(SETTINGS["end_speed"], rel=1e-9)
    default = cs.plan_scenario(cs.load_scenario(demo_scenario_path()))
    assert default.duration != pytest.approx(outcome.duration, rel=1e-6)


def test_library_plan_and_report_give_the_same_duration(scenario_file, tmp_path, capsys):
    expected = cs.plan_scenario(cs.load_scenario(scenario_file)).duration
    out = tmp_path / "plan"
    assert main(["plan", str(scenario_file), "-o", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["duration_s"] == expected and summary["method"] == "reachability"
    assert summary["format"] == "coordspace-plan/1"
    report = cs.workflow.build_report(scenario_file, tmp_path / "report")
    assert report.plan.duration == expected and report.passed
