"""The study progress line: done / total, the rate of the variants computed, the ETA."""

from __future__ import annotations

import io

from coordspace.cli_study import StudyProgress


class _Tty(io.StringIO):
    def isatty(self):
        return True


def test_rate_and_eta_count_only_the_variants_computed_in_this_run():
    bar = StudyProgress(io.StringIO())
    assert "ETA —" in bar.line(40, 100, None, now=100.0)  # 40 resumed: no rate yet
    line = bar.line(50, 100, {"status": "planned"}, now=110.0)  # 10 computed in 10 s
    assert "50/100" in line and "60/min" in line and "ETA 0:50" in line
    assert "last: planned" in line
    assert "ETA 138:53:20" in bar.line(41, 5041, None, now=200.0)  # 1 per 100 s, 5000 left


def test_the_bar_draws_only_on_a_terminal_and_clears_at_the_end():
    quiet = io.StringIO()
    StudyProgress(quiet)(1, 2, None)
    assert quiet.getvalue() == ""
    tty = _Tty()
    bar = StudyProgress(tty)
    bar(0, 2, None)
    bar(2, 2, {"status": "deadlock"})
    text = tty.getvalue()
    assert "0/2" in text and "2/2" in text and text.endswith(" " * 100 + "\r")
