"""Study files: field paths, variants, digest, and the messages of every refusal."""

from __future__ import annotations

import copy
import inspect
import itertools
import re
from decimal import Decimal
from pathlib import Path

import pytest
import yaml

from coordspace.exceptions import ScenarioError
from coordspace.io import demo_scenario_path, scenario_from_dict
from coordspace.io.scenario_schema import allowed_keys
from coordspace.study import (
    MAX_VARIANTS,
    apply_value,
    field_path_text,
    load_study,
    parse_field_path,
    study_from_dict,
)

DEMO = demo_scenario_path()
UR5E = Path(__file__).resolve().parents[2] / "examples" / "two_ur5e.yaml"
VARY = {"robots[1].base[0]": {"range": [0.85, 1.05, 5]},
        "robots[1].base[1]": [-0.62, -0.57, -0.52],
        "safety_margin": [0.0, 0.01]}


def _demo() -> dict:
    return yaml.safe_load(DEMO.read_text(encoding="utf-8"))


def _study(vary=None, **extra):
    return study_from_dict({"scenario": str(DEMO), "vary": vary or VARY, **extra},
                           source="study.yaml")


def _refused(pattern: str, data: dict, **kwargs) -> ScenarioError:
    data = {"scenario": str(DEMO), **data}
    with pytest.raises(ScenarioError) as info:
        study_from_dict(data, source="study.yaml", **kwargs)
    message = str(info.value)
    assert message.startswith("study.yaml: "), message
    assert re.search(pattern, message), message
    return info.value


# --- field paths ---------------------------------------------------------------------------

@pytest.mark.parametrize(("text", "keys"), [
    ("safety_margin", ("safety_margin",)),
    ("robots[1].base[0]", ("robots", 1, "base", 0)),
    ("robots[0].path.moves[2].arc.via[1]", ("robots", 0, "path", "moves", 2, "arc", "via", 1)),
    ("coordination.curve", ("coordination", "curve")),
])
def test_field_path_round_trip(text, keys):
    assert parse_field_path(text) == keys
    assert field_path_text(keys) == text


def test_field_path_canonical_text():
    assert field_path_text(parse_field_path("robots[01].base[000]")) == "robots[1].base[0]"


@pytest.mark.parametrize(("text", "why"), [
    ("", "empty"), ("[1].base", "must start with a key"), ("robots..base", "must follow"),
    ("robots.", "must follow"), ("robots[1", "not closed"), ("robots[-1]", "integer ≥ 0"),
    ("robots[x]", "integer ≥ 0"), ("robots[1]base", "unexpected 'b'"),
    ("robots[1] .base", "unexpected ' '"), ("1robots", "must start with a key"),
    ("a" * 300, "longer than"), ("robots[1](0)", "unexpected '\\('"),
])
def test_malformed_field_paths_are_refused(text, why):
    with pytest.raises(ScenarioError, match=f"^vary: .*is not a field path: .*{why}"):
        parse_field_path(text, "vary")


def test_apply_value_sets_in_place_and_creates_mappings():
    data = {"robots": [{"base": [0.0, 0.0]}], "coordination": None}
    value = [1.0, 2.0]
    apply_value(data, ("robots", 0, "base"), value, "robots[0].base")
    apply_value(data, ("coordination", "curve"), "s1", "coordination.curve")
    apply_value(data, ("robots", 0, "path", "blend_radius"), 0.1, "robots[0].path.blend_radius")
    assert data == {"robots": [{"base": [1.0, 2.0], "path": {"blend_radius": 0.1}}],
                    "coordination": {"curve": "s1"}}
    value.append(3.0)  # a deep copy is stored
    assert data["robots"][0]["base"] == [1.0, 2.0]
    with pytest.raises(ScenarioError, match=r"robots\[0\]\.base\[5\].*entry \[5\]"):
        apply_value(data, ("robots", 0, "base", 5), 1.0, "robots[0].base[5]")


# --- variants ------------------------------------------------------------------------------

def test_product_order_and_count_match_itertools():
    study = _study()
    expected = list(itertools.product([0.85, 0.9, 0.95, 1.0, 1.05], [-0.62, -0.57, -0.52],
                                      [0.0, 0.01]))
    assert len(study) == len(expected) == 30
    got = [tuple(v for _, v in variant.values) for variant in study.variants()]
    assert got == expected
    assert [variant.index for variant in study.variants()] == list(range(30))
    assert inspect.isgenerator(study.variants())
    names = [name for name, _ in study.variant(0).values]
    assert names == ["robots[1].base[0]", "robots[1].base[1]", "safety_margin"]
    assert study.variant(-1).values == study.variant(29).values
    with pytest.raises(IndexError, match="30 variants"):
        study.variant(30)


def test_zip_pairs_the_lists():
    study = _study({"robots[1].base[0]": [0.9, 1.0, 1.1], "safety_margin": [0.0, 0.01, 0.02]},
                   combine="zip")
    assert len(study) == 3
    assert [tuple(v for _, v in x.values) for x in study.variants()] == list(
        zip([0.9, 1.0, 1.1], [0.0, 0.01, 0.02], strict=True))


def test_range_values_are_exact_decimals():
    study = _study({"robots[1].base[0]": {"range": [0.85, 1.05, 5]},
                    "safety_margin": {"range": [0.03, 0.0, 4]},
                    "robots[1].base_angle": {"range": [2.6, 2.6, 1]}})
    base, margin, angle = (p.values for p in study.parameters)
    assert [Decimal(repr(v)) for v in base] == [Decimal(t) for t in
                                                ("0.85", "0.9", "0.95", "1.0", "1.05")]
    assert margin == (0.03, 0.02, 0.01, 0.0)
    assert angle == (2.6,)
    study = _study({"coordination.gridpoints": {"range": [500, 1000, 3]},
                    "robots[1].base[0]": {"range": [1, 2, 3]}})
    gridpoints, base = (p.values for p in study.parameters)
    assert gridpoints == (500, 750, 1000) and all(type(v) is int for v in gridpoints)
    assert base == (1.0, 1.5, 2.0)
    assert scenario_from_dict(study.variant(6).scenario).coordination.gridpoints == 1000


def test_variant_scenario_is_a_deep_copy_with_the_values():
    inline = _demo()
    before = copy.deepcopy(inline)
    study = study_from_dict({"scenario": inline, "vary": {"robots[1].base": [[0.9, -0.6],
                                                                              [1.0, -0.5]]}})
    one = study.variant(1)
    assert one.scenario["robots"][1]["base"] == [1.0, -0.5]
    one.scenario["robots"][1]["base"].append(9.0)
    one.scenario["robots"][0]["links"].clear()
    assert inline == before  # neither the caller's mapping ...
    assert study.scenario == before  # ... nor the study's is touched
    assert study.variant(1).scenario["robots"][1]["base"] == [1.0, -0.5]
    assert study.parameters[0].values == ([0.9, -0.6], [1.0, -0.5])
    assert study.scenario_source is None


def test_demo_variant_is_a_valid_scenario_with_the_varied_base():
    study = _study()
    variant = study.variant(17)
    values = dict(variant.values)
    assert study.scenario_source == str(DEMO)
    scenario = scenario_from_dict(variant.scenario, study.scenario_source)
    arm = scenario.robots[1].arm
    assert tuple(arm.base) == pytest.approx((values["robots[1].base[0]"],
                                             values["robots[1].base[1]"]), abs=0)
    assert scenario.safety_margin == values["safety_margin"]


@pytest.mark.parametrize("fixed", [{"coordination": "auto"}, {"coordination.curve": "auto"}])
def test_set_leaves_the_curve_to_the_planner(fixed):
    assert scenario_from_dict(_demo(), str(DEMO)).coordination.curve == "s1**2"
    study = _study({"safety_margin": [0.0, 0.01]}, set=fixed)
    assert study.fixed == tuple(fixed.items())
    assert study.scenario == _demo()  # as read, before set
    for variant in study.variants():
        assert scenario_from_dict(variant.scenario, str(DEMO)).coordination.curve is None


def test_set_then_vary_a_part_of_it():
    study = _study({"robots[1].base[0]": [0.9, 1.0]}, set={"robots[1].base": [0.5, -0.5]})
    assert [v.scenario["robots"][1]["base"] for v in study.variants()] == [[0.9, -0.5],
                                                                           [1.0, -0.5]]


def test_absent_fields_the_reader_accepts():
    study = _study({"robots[1].path.blend_radius": [0.0, 0.01],
                    "singularity_tolerance": [0.05, 0.1]})
    variant = study.variant(3)
    assert variant.scenario["robots"][1]["path"]["blend_radius"] == 0.01
    assert variant.scenario["singularity_tolerance"] == 0.1
    inline = {k: v for k, v in _demo().items() if k != "coordination"}
    study = study_from_dict({"scenario": inline, "vary": {"coordination.method": [
        "reachability", "integration"]}})
    assert study.variant(1).scenario["coordination"] == {"method": "integration"}


def test_three_d_field_paths_are_accepted():
    study = study_from_dict({"scenario": "two_ur5e.yaml", "vary": {
        "robots[1].base.xyz[0]": [0.95, 1.0], "robots[0].configuration.elbow": ["up", "down"],
        "robots[0].path.orientation.rpy[2]": [0.0, 0.1],
        "robots[1].capsules": [[{"link": "wrist_3_link", "a": [0, 0, 0], "b": [0, 0, 0.1],
                                 "radius": 0.05}]]}}, base_dir=UR5E.parent)
    assert len(study) == 8
    assert study.scenario_source == str(UR5E)
    assert study.variant(7).scenario["robots"][1]["base"]["xyz"] == [1.0, 0.0, 0.0]
    with pytest.raises(ScenarioError, match=r"robots\[1\]\.base is a mapping, not a list "
                                            r"\(its keys: xyz, rpy\)"):
        study_from_dict({"scenario": str(UR5E), "vary": {"robots[1].base[0]": [1.0]}})
    with pytest.raises(ScenarioError, match=r"unknown part 'xzy' .*did you mean 'xyz'"):
        study_from_dict({"scenario": str(UR5E), "vary": {"robots[1].base.xzy": [[1, 0, 0]]}})


# --- the schema against the scenario reader itself -----------------------------------------

def _reader_message(data: dict) -> str:
    try:
        scenario_from_dict(data, str(DEMO))
    except Exception as exc:  # any failure: only its message is read
        return str(exc)
    return ""


@pytest.mark.parametrize("where", [(), ("robots", 1), ("robots", 1, "path"),
                                   ("robots", 1, "links", 0), ("coordination",)])
def test_allowed_keys_are_what_the_reader_accepts(where):
    allowed = allowed_keys(where, _demo())
    assert allowed
    data = _demo()
    node = data
    for key in where:
        node = node[key]
    node["bogus_key"] = 1
    assert "unknown key" in _reader_message(data)
    for key in allowed:
        data = _demo()
        node = data
        for part in where:
            node = node[part]
        node.setdefault(key, 0.5)
        assert "unknown key" not in _reader_message(data), key


def test_allowed_keys_none_where_no_mapping():
    assert allowed_keys(("robots",), _demo()) is None
    assert allowed_keys(("robots", 1, "base"), _demo()) is None
    assert allowed_keys(("robots", 1, "path", "moves", 0), _demo()) == ("line", "arc")


# --- digest --------------------------------------------------------------------------------

def _write(folder: Path, name: str, data: dict) -> Path:
    path = folder / name
    path.write_text(yaml.safe_dump(data, sort_keys=False), encoding="utf-8")
    return path


def test_digest_ignores_key_order_and_address(tmp_path):
    scenario = _demo()
    reordered = dict(reversed(list(scenario.items())))
    reordered["robots"] = [dict(reversed(list(r.items()))) for r in scenario["robots"]]
    _write(tmp_path, "a.yaml", scenario)
    _write(tmp_path, "b.yaml", reordered)
    one = load_study(_write(tmp_path, "s1.yaml", {"scenario": "a.yaml", "vary": VARY,
                                                  "set": {"gravity": 0.0, "name": "x"}}))
    two = load_study(_write(tmp_path, "s2.yaml", {"set": {"name": "x", "gravity": 0.0},
                                                  "address": "tcp://10.0.0.5:8786",
                                                  "combine": "product", "vary": VARY,
                                                  "scenario": "b.yaml"}))
    assert one.digest == two.digest
    assert re.fullmatch("[0-9a-f]{64}", one.digest)
    assert two.address == "tcp://10.0.0.5:8786"
    assert one.source == str(tmp_path / "s1.yaml")


def test_digest_changes_with_the_study():
    base = _study().digest
    assert _study().digest == base
    changed_value = {**VARY, "safety_margin": [0.0, 0.02]}
    changed_order = dict(reversed(list(VARY.items())))
    scenario = _demo()
    scenario["gravity"] = 1.0
    inline = study_from_dict({"scenario": scenario, "vary": VARY}).digest
    digests = {base, _study(changed_value).digest, _study(changed_order).digest, inline,
               _study(set={"coordination": "auto"}).digest,
               _study({"safety_margin": [0.0, 0.01], "robots[1].base[0]": [0.9, 1.0]},
                      combine="zip").digest}
    assert len(digests) == 6


# --- refusals ------------------------------------------------------------------------------

@pytest.mark.parametrize(("vary", "pattern"), [
    ({"robots[1].bsae[0]": [1.0]}, r"vary\.robots\[1\]\.bsae\[0\]: unknown part 'bsae' of "
     r"robots\[1\] \(valid keys: name, base, .*; did you mean 'base'\?\)"),
    ({"safty_margin": [0.0]}, "unknown part 'safty_margin' of the scenario .*safety_margin"),
    ({"robots[2].base[0]": [1.0]}, r"index 2 out of range \(robots has 2 entries\)"),
    ({"robots[1].base[2]": [1.0]}, r"index 2 out of range \(robots\[1\]\.base has 2 entries"),
    ({"robots[1].base[0].x": [1.0]}, r"robots\[1\]\.base\[0\] is a number .*not a mapping"),
    ({"robots.name": ["a"]}, r"robots is a list of 2, not a mapping \(index it"),
    ({"name[0]": ["a"]}, "name is a string, not a list"),
    ({"robots[1].no_load_speeds[0]": [1.0]}, "not in the scenario, so it has no entry"),
    ({"robots[1].links[0].mas": [1.0]}, "unknown part 'mas' .*did you mean 'mass'"),
    ({"robots[1].base[0]": {"range": [0.9, 1.0, 0]}}, r"range\[2\]: .*integer from 1"),
    ({"robots[1].base[0]": {"range": [0.9, 1.0, 2.0]}}, r"range\[2\]: .*integer from 1"),
    ({"robots[1].base[0]": {"range": [0.9, 1.0, 1]}}, r"range: count 1 .*stop must equal"),
    ({"robots[1].base[0]": {"range": [0.9, 0.9, 3]}}, r"range: start = stop .*3 equal"),
    ({"robots[1].base[0]": {"range": [0.9, float("nan"), 3]}}, r"range\[1\]: must be a finite"),
    ({"robots[1].base[0]": {"range": [0.9, 1.0]}}, r"range: must be \[start, stop, count\]"),
    ({"robots[1].base[0]": {"range": [0.9, 1.0, 3], "step": 1}},
     r"base\[0\]\.step: unknown key .*valid keys: range"),
    ({"robots[1].base[0]": 0.9}, r"base\[0\]: must be a list of values or \{range"),
    ({"robots[1].base[0]": []}, r"base\[0\]: must list at least one value"),
    ({"robots[1].base[0]": [0.9, 1.0, 0.9]}, r"base\[0\]: value 0.9 is listed twice "
     r"\(items 0 and 2\)"),
    ({"robots[1].base[0]": [1, 1.0]}, "listed twice"),
    ({"robots[1].base": [[0.9, 0.1], [0.9, 0.1]]}, "listed twice"),
    ({"robots[1].base[0]": [0.9], "robots[01].base[0]": [1.0]},
     r"the same field as 'robots\[1\]\.base\[0\]' \(written 'robots\[01\]\.base\[0\]'\)"),
    ({"robots[1].base[0]": [0.9], "robots[1].base": [[1.0, 0.0]]},
     r"vary\.robots\[1\]\.base: overlaps robots\[1\]\.base\[0\]"),
    ({"robots[1]..base": [0.9]}, "is not a field path"),
    ({}, "vary: must list at least one field path"),
])
def test_bad_vary_entries_name_the_field(vary, pattern):
    _refused(pattern, {"vary": vary})


@pytest.mark.parametrize(("data", "pattern"), [
    ({"combine": "prodcut"}, "combine: must be product .*or zip .*did you mean 'product'"),
    ({"combine": 3}, "combine: must be product"),
    ({"scenari": "x.yaml"}, "scenari: unknown key; did you mean 'scenario'"),
    ({"address": "http://host:8786"}, "address: must be a Dask scheduler address .*tcp, tls"),
    ({"address": "tcp://host:99999"}, "address: its port must be from 1 to 65535"),
    ({"address": "tcp://"}, "address: must be"),
    ({"address": 8786}, "address: must be"),
    ({"set": {"robots[1].base[0]": 1.0}}, r"vary\.robots\[1\]\.base\[0\]: the same field is "
     "also in set"),
    ({"set": {"robots[1].base[0].x": 1.0}}, r"set\.robots\[1\]\.base\[0\]\.x: .*not a mapping"),
    ({"set": {"coordination": "auto"}, "vary": {"coordination.curve": ["s1"]}},
     "coordination is a string"),
    ({"set": ["coordination"]}, "set: must be a mapping of field paths"),
])
def test_bad_study_keys_name_the_field(data, pattern):
    _refused(pattern, {"vary": {"robots[1].base[0]": [0.9, 1.0]}, **data})


def test_good_addresses():
    for address in ("tcp://10.0.0.5:8786", "tls://scheduler.example.org:8786", "ws://h",
                    "ucx://[::1]:13337", "inproc://192.168.1.2/1234/1"):
        assert _study(address=address).address == address


def test_zip_length_mismatch_names_the_lengths():
    _refused(r"vary: combine: zip needs lists of one length, got robots\[1\]\.base\[0\]: 2, "
             "safety_margin: 3", {"vary": {"robots[1].base[0]": [0.9, 1.0],
                                           "safety_margin": [0.0, 0.01, 0.02]},
                                  "combine": "zip"})


def test_too_many_variants_needs_force():
    vary = {"robots[1].base[0]": {"range": [0.8, 1.2, 1000]},
            "safety_margin": {"range": [0.0, 0.1, 101]}}
    error = _refused(r"vary: the study has 101000 variants \(1000 × 101\), more than the "
                     r"100000 accepted; use --force to go ahead", {"vary": vary})
    assert error.value == 101000 > MAX_VARIANTS
    study = study_from_dict({"scenario": str(DEMO), "vary": vary}, force=True)
    assert len(study) == 101000
    assert dict(study.variant(100999).values) == {"robots[1].base[0]": 1.2,
                                                   "safety_margin": 0.1}


def test_missing_scenario_file_names_the_resolved_path(tmp_path):
    path = _write(tmp_path, "study.yaml", {"scenario": "cells/nope.yaml", "vary": VARY})
    with pytest.raises(ScenarioError) as info:
        load_study(path)
    message = str(info.value)
    assert message.startswith(f"{path}: scenario: no such scenario file")
    assert str(tmp_path / "cells" / "nope.yaml") in message
    with pytest.raises(ScenarioError, match="no such study file"):
        load_study(tmp_path / "other.yaml")


def test_study_file_must_be_a_mapping(tmp_path):
    path = tmp_path / "s.yaml"
    path.write_text("- 1\n- 2\n", encoding="utf-8")
    with pytest.raises(ScenarioError, match="study: must be a mapping with scenario and vary"):
        load_study(path)
    with pytest.raises(ScenarioError, match="scenario: must be a scenario file's path"):
        study_from_dict({"scenario": 3, "vary": VARY})
    with pytest.raises(ScenarioError, match="scenario: required field is missing"):
        study_from_dict({"vary": VARY})
