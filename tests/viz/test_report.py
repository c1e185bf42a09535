"""The HTML report: one self-contained file, embedded images, escaping, a real browser."""

from __future__ import annotations

import base64
import io
import re
import shutil
import subprocess
from pathlib import Path
from types import SimpleNamespace

import pytest
import yaml

from coordspace.cspace import map_coordination_space
from coordspace.exceptions import ModelError
from coordspace.io import demo_scenario_path, load_scenario, scenario_from_dict
from coordspace.io.plan_folder import MANIFEST_NAME
from coordspace.timing import CoordinationCurve, time_scale
from coordspace.viz import report_sections
from coordspace.viz.report import REPORT_NAME, render_report
from coordspace.workflow import build_report, write_report

SECTIONS = ("overview", "scenario", "animation", "cspace", "comparison", "trajectory",
            "verification")
IMG = re.compile(r"<img\b[^>]*>")
SRC = re.compile(r'\bsrc="([^"]*)"')
CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
needs_chromium = pytest.mark.skipif(
    CHROMIUM is None, reason="chromium is not installed (Debian: apt-get install chromium)")


def auto_demo(folder: Path) -> Path:
    """The demo scenario with coordination: auto (the planner chooses the curve)."""
    data = yaml.safe_load(demo_scenario_path().read_text())
    data["coordination"].pop("curve")
    path = folder / "auto.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    """build_report on the demo with coordination: auto, with its progress calls."""
    out = tmp_path_factory.mktemp("report") / "out"
    calls = []
    result = build_report(auto_demo(out.parent), out,
                          progress=lambda f, s: calls.append((f, s)), resolution=200)
    assert result.passed and result.checks_passed == result.checks_total == 3
    return result.path, calls


def _images(text: str) -> list[tuple[str, bytes]]:
    """(mime, decoded bytes) of every <img>; fails on any src that is not a base64 data URI."""
    out = []
    for tag in IMG.findall(text):
        (src,) = SRC.findall(tag)
        match = re.fullmatch(r"data:(image/(?:png|gif));base64,([A-Za-z0-9+/=]+)", src)
        assert match, src[:60]
        out.append((match.group(1), base64.b64decode(match.group(2), validate=True)))
    return out


def test_one_self_contained_file_with_every_section(built):
    path, calls = built
    assert path.name == REPORT_NAME
    # nothing else, no temporary: the report and the manifest of its run
    assert sorted(p.name for p in path.parent.iterdir()) == [MANIFEST_NAME, REPORT_NAME]
    text = path.read_text(encoding="utf-8")
    for anchor in SECTIONS:
        assert f'<section id="{anchor}">' in text
    for fragment in ("scenario: two-scara-crossing", "straight s2 = s1", "delay (robot 1 first)",
                     "coordination diagram", "collides", "makespan [s]", "gap to the lower bound",
                     "certified minimum clearance [mm]", "planning time [s]",
                     "audit passed", "the chosen curve is certified collision-free",
                     "independent verification of the 1000 Hz export", "open-loop drift",
                     "a torque saturated", "Content-Security-Policy"):
        assert fragment in text, fragment
    assert "<script" not in text.lower() and "<link" not in text.lower()
    assert not re.search(r'(src|href)="(?!data:|#)', text)  # nothing fetched, links in-page
    fractions = [f for f, _ in calls]
    assert fractions == sorted(fractions) and fractions[0] == 0.0 and fractions[-1] == 1.0


def test_images_are_data_uris_that_decode(built):
    from PIL import Image

    images = _images(built[0].read_text(encoding="utf-8"))
    kinds = [mime for mime, _ in images]
    assert kinds.count("image/gif") == 1 and kinds.count("image/png") == 6
    for mime, data in images:
        with Image.open(io.BytesIO(data)) as im:
            assert im.format == mime.split("/")[1].upper()
            assert im.size[0] > 100 and im.size[1] > 100
            if im.format == "GIF":
                assert im.n_frames == 120


def _hostile_scenario():
    data = yaml.safe_load(demo_scenario_path().read_text())
    data["name"] = '<script>alert("x")</script> & $\\notacommand$'
    data["robots"][0]["name"] = "<b>left</b>"
    return scenario_from_dict(data)


def test_user_strings_are_escaped(tmp_path):
    scenario = _hostile_scenario()
    rows = [{"method": "<img src=x onerror=alert(1)>", "makespan_s": 0.5,
             "gap_to_lower_bound": 0.05, "min_clearance_m": 0.07722, "planning_time_s": None}]
    path = write_report(scenario, tmp_path, comparison=rows,
                        verification=[("<i>check</i>", False, "a < b & c > d")])
    text = path.read_text(encoding="utf-8")
    assert "<script" not in text and "<b>left" not in text and "<i>check" not in text
    assert "&lt;script&gt;alert(&quot;x&quot;)&lt;/script&gt; &amp; $\\notacommand$" in text
    assert "&lt;img src=x onerror=alert(1)&gt;" in text and "a &lt; b &amp; c &gt; d" in text
    assert len(IMG.findall(text)) == 1  # the workspace only: the method name stayed text
    cells = re.findall(r"<td>([^<]*)</td>", text)
    assert ["0.5000", "5.00", "77.22", "—"] == cells[1:5]
    assert '<span class="badge fail">FAIL</span>' in text


def test_a_planner_result_supplies_curves_trajectory_map_and_rows():
    scenario = load_scenario(demo_scenario_path())
    chosen = CoordinationCurve.from_expression("s1**2")
    best = SimpleNamespace(method="planner", curve=chosen,
                           trajectory=time_scale(scenario, chosen, gridpoints=200))
    baselines = (SimpleNamespace(method="straight s2 = s1", curve=CoordinationCurve.diagonal()),
                 SimpleNamespace(method="delay (robot 2 first)", curve=None))
    rows = [{"method": "planner", "makespan_s": best.trajectory.duration,
             "gap_to_lower_bound": 0.0123, "min_clearance_m": 0.05, "planning_time_s": 0.7},
            {"method": "delay (robot 2 first)", "makespan_s": float("inf"),
             "gap_to_lower_bound": float("inf"), "min_clearance_m": float("nan"),
             "planning_time_s": 0.1, "note": "no certified delay"}]
    plan = SimpleNamespace(best=best, baselines=baselines, lower_bound=0.4, rows=rows,
                           coordination_map=map_coordination_space(scenario, resolution=60))
    text = render_report(scenario, plan=plan)
    caption = re.search(r"Curves: ([^<]*)\.</figcaption>", text).group(1).split("; ")
    assert caption[:2] == ["planner (chosen)", "straight s2 = s1"]  # the failed one: no curve
    assert "delay (robot 2 first)" not in caption
    assert "Lower bound T_lb = max(T1*, T2*) = 0.4000 s" in text and "gap to T_lb" in text
    assert "<td>1.23</td>" in text and "<td>no certified delay</td>" in text
    assert re.search(r"<td>delay \(robot 2 first\)</td><td>—</td><td>—</td><td>—</td>", text)
    for note in ("Not mapped.", "No methods compared.", "No trajectory."):
        assert note not in text
    assert len(IMG.findall(text)) == 6  # workspace, CS map, four profiles (no animation given)


def test_missing_inputs_say_so_and_objects_with_lines(tmp_path):
    class Verification:
        passed = False

        def lines(self):
            return ["replayed: 0.4 mm <closer> than certified", "audit FAILED"]

    text = render_report(load_scenario(demo_scenario_path()), verification=Verification())
    for anchor in SECTIONS:
        assert f'<section id="{anchor}">' in text
    for note in ("No animation", "Not mapped.", "No methods compared.", "No trajectory."):
        assert note in text
    assert "replayed: 0.4 mm &lt;closer&gt; than certified\naudit FAILED</pre>" in text
    assert "<dd>FAILED</dd>" in text


def test_write_is_atomic_and_bad_gif_rejected(tmp_path, monkeypatch):
    scenario = load_scenario(demo_scenario_path())
    (tmp_path / REPORT_NAME).write_text("old")
    with pytest.raises(ModelError, match="animation_gif"):
        write_report(scenario, tmp_path, animation_gif=b"\x89PNG not a gif")

    def broken(*args):
        raise RuntimeError("figure failed")

    monkeypatch.setattr("coordspace.viz.report.comparison_section", broken)
    with pytest.raises(RuntimeError, match="figure failed"):
        write_report(scenario, tmp_path)
    assert [p.name for p in tmp_path.iterdir()] == [REPORT_NAME]
    assert (tmp_path / REPORT_NAME).read_text() == "old"


def test_comparison_columns_are_documented():
    keys = [key for key, _, _ in report_sections.COMPARISON_COLUMNS]
    assert keys == ["method", "makespan_s", "gap_to_lower_bound", "min_clearance_m",
                    "planning_time_s", "lower_bound_s", "note"]
    # every column is a field of the planner's rows
    from coordspace.planning import ComparisonRow

    assert set(keys) <= set(ComparisonRow.__dataclass_fields__)


# ---------------------------------------------------------------- a real headless browser
_PROBE = """<script>
window.addEventListener("load", () => {
  for (const img of document.images) {
    img.setAttribute("data-natural", img.naturalWidth + "x" + img.naturalHeight);
  }
  document.body.setAttribute("data-probe", "done");
});
</script>"""


def _chromium(page: Path, tmp_path: Path, *args: str) -> subprocess.CompletedProcess:
    profile = tmp_path / f"profile-{page.stem}"
    return subprocess.run(
        [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--no-first-run", f"--user-data-dir={profile}", "--enable-logging=stderr", "--v=0",
         "--virtual-time-budget=5000", *args, page.as_uri()],
        capture_output=True, text=True, timeout=90, check=False)


def _console(log: str) -> list[str]:
    return [line for line in log.splitlines()
            if ":CONSOLE" in line or "Uncaught" in line or "Content Security Policy" in line]


@needs_chromium
def test_console_check_catches_errors(tmp_path):
    """The log check below is not vacuous: a page with an error shows up in it."""
    page = tmp_path / "broken.html"
    page.write_text("<!DOCTYPE html><html><body><script>undefined_fn();</script></body></html>")
    res = _chromium(page, tmp_path, "--dump-dom")
    assert res.returncode == 0, res.stderr[-2000:]
    assert any("Uncaught" in line for line in _console(res.stderr))


@needs_chromium
def test_renders_in_headless_chromium(built, tmp_path):
    from PIL import Image, ImageStat

    report = built[0]
    text = report.read_text(encoding="utf-8")
    n_images = len(IMG.findall(text))
    # a test-only copy with a probe that writes each image's decoded size into the DOM (the
    # report's own policy forbids scripts, so the copy drops it)
    probe = tmp_path / "probe.html"
    probe.write_text(re.sub(r'<meta http-equiv="Content-Security-Policy"[^>]*>\n', "", text)
                     .replace("</body>", _PROBE + "</body>"), encoding="utf-8")
    res = _chromium(probe, tmp_path, "--dump-dom")
    assert res.returncode == 0, res.stderr[-2000:]
    assert 'data-probe="done"' in res.stdout
    sizes = [tuple(map(int, m)) for m in re.findall(r'data-natural="(\d+)x(\d+)"', res.stdout)]
    assert len(sizes) == n_images == 7 and all(w > 0 and h > 0 for w, h in sizes)
    assert not _console(res.stderr), _console(res.stderr)

    shot = tmp_path / "report.png"  # the report itself, with its policy, as a user opens it
    res = _chromium(report, tmp_path, "--hide-scrollbars", "--window-size=1200,2400",
                    f"--screenshot={shot}")
    assert res.returncode == 0, res.stderr[-2000:]
    assert not _console(res.stderr), _console(res.stderr)
    with Image.open(shot) as im:
        assert im.size == (1200, 2400)
        assert max(hi - lo for lo, hi in ImageStat.Stat(im.convert("L")).extrema) > 100
