"""The numbered examples run as scripts and print what they promise."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = sorted((Path(__file__).parents[1] / "examples").glob("[0-9][0-9]_*.py"))
EXPECTED = {
    "01_arm_kinematics.py": "min |sin θ2| along the path",
    "02_coordination_space.py": "certified clearance ≥",
    "03_time_scaling.py": "audit passed",
    "04_planning.py": "above the lower bound",
    "05_verify.py": ": passed",
}


def test_the_examples_are_numbered_and_known():
    assert [p.name for p in EXAMPLES] == sorted(EXPECTED)


@pytest.mark.parametrize("script", EXAMPLES, ids=[p.name for p in EXAMPLES])
def test_example_runs(script, tmp_path):
    res = subprocess.run([sys.executable, str(script), str(tmp_path)], capture_output=True,
                         text=True, cwd=tmp_path, timeout=600)
    assert res.returncode == 0, res.stderr
    assert EXPECTED[script.name] in res.stdout
