"""Scenario files from a hostile or careless world: YAML 1.2 numbers, alias bombs, huge files
and values, values Python cannot hold. Each gives one short line, quickly, or loads."""

from __future__ import annotations

import copy
import math

import pytest
import yaml

from coordspace import demo_scenario_path, load_scenario
from coordspace.exceptions import ECHO_LIMIT, CoordspaceError
from coordspace.io import yaml_safe
from coordspace.io.scenario_file import MAX_NAME_LENGTH
from coordspace.io.yaml_safe import MAX_ALIAS_NODES, MAX_FILE_BYTES, _Loader, _parse_yaml, _PyLoader

DEMO_TEXT = demo_scenario_path().read_text()
DEMO = yaml.safe_load(DEMO_TEXT)
LOADERS = [pytest.param(_PyLoader, id="python")]
if _Loader is not _PyLoader:
    LOADERS.append(pytest.param(_Loader, id="libyaml"))
#: An error message is one line: what, where, and at most ECHO_LIMIT characters of a value.
SHORT = 400


def _write(tmp_path, text: str, name: str = "s.yaml"):
    f = tmp_path / name
    f.write_text(text, encoding="utf-8")
    return f


def _error(path) -> str:
    with pytest.raises(CoordspaceError) as info:
        load_scenario(path)
    text = str(info.value)
    assert "\n" not in text
    assert len(text) < SHORT, text[:SHORT]
    return text


# ------------------------------------------------------------------ YAML 1.2 numbers
@pytest.mark.parametrize("loader", LOADERS)
@pytest.mark.parametrize(
    ("text", "value"),
    [
        ("1e-3", 1e-3), ("1E+5", 1e5), ("1e5", 1e5), (".5", 0.5), ("-.5", -0.5), ("+.5", 0.5),
        ("-2.5e-7", -2.5e-7), ("2.", 2.0), ("1.0e-3", 1e-3), ("6.8523015e+5", 6.8523015e5),
        ("1_000.5", 1000.5), (".inf", math.inf), ("-.Inf", -math.inf),
    ],
)
def test_yaml_12_floats(loader, text, value):
    data = _parse_yaml(f"a: {text}\nb: [{text}]\n", "t.yaml", loader)
    assert type(data["a"]) is float and data["a"] == value
    assert data["b"] == [value]


@pytest.mark.parametrize("loader", LOADERS)
@pytest.mark.parametrize(
    ("text", "value"),
    [
        ("12", 12), ("-3", -3), ("0", 0), ("1_000", 1000), ("0x1e3", 0x1E3), ("0o17", "0o17"),
        ('"1e-3"', "1e-3"), ("'1e-3'", "1e-3"), ("s1**2", "s1**2"), ("2*s1", "2*s1"),
        ("1e-3*s1", "1e-3*s1"), ("1.2.3", "1.2.3"), ("e5", "e5"), (".", "."), ("1e", "1e"),
        ("true", True), ("~", None),
    ],
)
def test_other_scalars_keep_their_yaml_11_types(loader, text, value):
    got = _parse_yaml(f"a: {text}\n", "t.yaml", loader)["a"]
    assert got == value and type(got) is type(value)


def test_safety_margin_in_scientific_notation(tmp_path):
    text = DEMO_TEXT.replace("safety_margin: 0.0 ", "safety_margin: 1e-3", 1)
    assert "safety_margin: 1e-3" in text
    assert load_scenario(_write(tmp_path, text)).safety_margin == 1e-3


def test_quoted_number_is_still_not_a_number(tmp_path):
    text = DEMO_TEXT.replace("safety_margin: 0.0 ", 'safety_margin: "1e-3"', 1)
    assert "safety_margin: must be a finite number, got '1e-3'" in _error(_write(tmp_path, text))


# ------------------------------------------------------------------ aliases
BOMB = "".join(
    [f'a: &a [{", ".join(["lol"] * 9)}]\n']
    + [f"{c}: &{c} [{', '.join([f'*{p}'] * 9)}]\n"
       for p, c in zip("abcdefgh", "bcdefghi", strict=True)])


@pytest.mark.parametrize("loader", LOADERS)
def test_billion_laughs_is_refused_before_expansion(tmp_path, loader, monkeypatch):
    assert len(BOMB) < 1000 and BOMB.count("*") == 72  # 9**9 = 387 420 489 "lol"s
    monkeypatch.setattr(yaml_safe, "_Loader", loader)
    text = _error(_write(tmp_path, BOMB, "bomb.yaml"))
    assert text.startswith(f"{tmp_path / 'bomb.yaml'}: YAML aliases refused at line 8, column 4: "
                           "its aliases would add ")
    assert f"more than the {MAX_ALIAS_NODES} accepted" in text


def test_alias_bomb_inside_a_scenario_field(tmp_path):
    bomb = BOMB.replace("\n", "\n  ").rstrip()
    text = DEMO_TEXT.replace("coordination:\n", f"coordination:\n  x:\n  {bomb}\n", 1)
    assert "YAML aliases refused at line" in _error(_write(tmp_path, text))


@pytest.mark.parametrize("loader", LOADERS)
def test_recursive_alias_is_refused(tmp_path, loader, monkeypatch):
    monkeypatch.setattr(yaml_safe, "_Loader", loader)
    text = _error(_write(tmp_path, "a: &x [1, *x]\n", "loop.yaml"))
    assert text.endswith("loop.yaml: YAML aliases refused at line 1, column 4: an alias refers "
                         "to a node that contains it (a recursive structure)")


def test_a_few_small_aliases_are_fine(tmp_path):
    text = (DEMO_TEXT.replace("    links:                    #", "    links: &scara        #", 1)
            .replace("""    links:
      - {length: 0.5, mass: 4.0, com: 0.22, inertia: 0.09, radius: 0.03}
      - {length: 0.4, mass: 2.0, com: 0.2, radius: 0.025}
    torque_limits: [25.0, 7.0]
    joint_velocity_limits: [6.0, 8.0]
    joint_limits: [[-2.6, 2.6], [-2.7, 2.7]]
    path_speed_limit: 5.0""", """    links: *scara
    torque_limits: [25.0, 7.0]
    joint_velocity_limits: [6.0, 8.0]
    joint_limits: [[-2.6, 2.6], [-2.7, 2.7]]
    path_speed_limit: 5.0"""))
    assert text.count("*scara") == 1
    left, right = load_scenario(_write(tmp_path, text)).robots
    assert left.arm.links == right.arm.links


def test_many_aliases_of_one_scalar_add_their_count(tmp_path):
    text = "a: &x 1\nb: [" + ", ".join(["*x"] * (MAX_ALIAS_NODES + 1)) + "]\n"
    assert f"aliases would add {MAX_ALIAS_NODES + 1} nodes" in _error(_write(tmp_path, text))
    text = "a: &x 1\nb: [" + ", ".join(["*x"] * 20) + "]\n"
    assert "scenario: must be a mapping" not in _error(_write(tmp_path, text))  # not refused


# ------------------------------------------------------------------ sizes
def test_file_larger_than_the_cap_is_refused_unread(tmp_path):
    f = tmp_path / "huge.yaml"
    with f.open("wb") as out:
        out.write(b"name: [")
        out.truncate(52_000_000)  # a sparse 52 MB file
    text = _error(f)
    assert text == (f"{f}: the file is 52 MB, larger than the {MAX_FILE_BYTES / 1e6:g} MB a "
                    "scenario file may have; is it the right file?")


def test_too_many_nodes_are_refused_before_they_are_built(tmp_path, monkeypatch):
    monkeypatch.setattr(yaml_safe, "MAX_NODES", 1000)
    items = ", ".join(["1"] * 2000)
    text = DEMO_TEXT.replace("name: left", f"name: [{items}]", 1)
    assert _error(_write(tmp_path, text)).endswith(
        "s.yaml: more than 1000 YAML values (numbers, strings, lists, mappings) by line 13, far "
        "more than a scenario needs; is it the right file?")


HUGE_LIST = "[" + ", ".join(["1"] * 100_000) + "]"
HUGE_TEXT = "x" * 1_000_000


@pytest.mark.parametrize(
    ("old", "field"),
    [
        ("name: two-scara-crossing (reconstruction of Lee & Bien's example)", "name"),
        ("name: left", "robots[0].name"),
        ("elbow: positive", "robots[0].elbow"),
        ("torque_limits: [25.0, 7.0]", "robots[0].torque_limits"),
        ("base: [0.0, 0.0]", "robots[0].base"),
        ("waypoints: [[0.70, 0.30], [0.51, -0.24]]", "robots[0].path.waypoints"),
        ('curve: "s1**2"', "coordination.curve"),
        ("safety_margin: 0.0", "safety_margin"),
        ("com: 0.22", "robots[0].links[0].com"),
    ],
)
@pytest.mark.parametrize("huge", ["list", "string"])
def test_huge_values_are_echoed_short(tmp_path, old, field, huge):
    key = old.split(":")[0]
    value = HUGE_LIST if huge == "list" else HUGE_TEXT
    text = DEMO_TEXT.replace(old, f"{key}: {value}", 1)
    assert text != DEMO_TEXT
    message = _error(_write(tmp_path, text))
    assert f": {field}" in message or f" {field}:" in message, message
    assert len(message) < 2 * ECHO_LIMIT + 200


def test_huge_unknown_key_and_move_kind_are_cut_short(tmp_path):
    data = copy.deepcopy(DEMO)
    data["k" * 1000] = 1
    message = _error(_write(tmp_path, yaml.safe_dump(data)))
    assert "unknown key" in message and "kkkk…" in message
    data = copy.deepcopy(DEMO)
    data["robots"][0]["path"] = {"start": [0.7, 0.3], "moves": [{"m" * 1000: [0.5, -0.2]}]}
    message = _error(_write(tmp_path, yaml.safe_dump(data, width=10**6)))
    assert "must be 'line' or 'arc'" in message and "mmmm…" in message


# ------------------------------------------------------------------ values Python cannot hold
@pytest.mark.parametrize(
    ("old", "new", "fragment"),
    [
        ("safety_margin: 0.0", "safety_margin: " + "9" * 5000,
         "invalid YAML at line 11, column 16: the integer has 5000 digits, too many"),
        ("name: left", "name: 2024-13-45",
         "invalid YAML at line 13, column 11: cannot read the value '2024-13-45': month must be "
         "in 1..12"),
        ("gravity: 0.0", "{[1, 2]: 3}: 0.0",
         "invalid YAML at line 10, column 2: found a key that is not a single value"),
        ("gravity: 0.0", "gravity: !!float abc",
         "invalid YAML at line 10, column 10: cannot read the value 'abc'"),
        ("gravity: 0.0", "gravity: " + "[" * 2000 + "]" * 2000, "invalid YAML"),
    ],
)
def test_values_python_cannot_hold_are_yaml_errors(tmp_path, old, new, fragment):
    assert fragment in _error(_write(tmp_path, DEMO_TEXT.replace(old, new, 1)))


def test_duplicate_huge_key_is_cut_short(tmp_path):
    key = "k" * 500
    message = _error(_write(tmp_path, f"{key}: 1\n{key}: 2\n"))
    assert "duplicate key 'kkkk" in message and "k...k" in message


# ------------------------------------------------------------------ bounded fields
@pytest.mark.parametrize("name", ["x" * (MAX_NAME_LENGTH + 1), "", "  ", "two\nlines", "tab\t"])
def test_names_are_short_printable_lines(tmp_path, name):
    data = copy.deepcopy(DEMO)
    data["robots"][1]["name"] = name
    assert (f"robots[1].name: must be a name of 1 to {MAX_NAME_LENGTH} printable characters, "
            "on one line") in _error(_write(tmp_path, yaml.safe_dump(data)))


def test_names_of_any_script_are_fine(tmp_path):
    data = copy.deepcopy(DEMO)
    data["robots"][0]["name"], data["robots"][1]["name"] = "左臂 🤖", "x" * MAX_NAME_LENGTH
    sc = load_scenario(_write(tmp_path, yaml.safe_dump(data, allow_unicode=True)))
    assert sc.robots[0].name == "左臂 🤖"


@pytest.mark.parametrize("gridpoints", [10**40, 10**7 + 1, 1])
def test_gridpoints_are_bounded(tmp_path, gridpoints):
    data = copy.deepcopy(DEMO)
    data["coordination"]["gridpoints"] = gridpoints
    assert "coordination.gridpoints: must be an integer from 2 to 10000000" in _error(
        _write(tmp_path, yaml.safe_dump(data)))
