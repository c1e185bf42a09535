"""The ``coordspace study`` command: parses its options, shows progress, prints the result.

Everything it does is :func:`coordspace.study.run_study` (the library decides; this only
parses and prints). See :mod:`coordspace.cli` for the exit codes.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

__all__ = ["add_study_parser"]

EXIT_INTERRUPTED = 130


class StudyProgress:
    """One line on stderr (only on a terminal): done / total, rate, ETA, the last status."""

    def __init__(self, stream=None):
        self.stream = stream or sys.stderr
        self.active = self.stream.isatty()
        self.started = time.perf_counter()
        self.first = None

    def line(self, done: int, total: int, row: dict | None, now: float) -> str:
        """The progress line after ``done`` of ``total`` variants at time ``now``."""
        if self.first is None:
            self.first = (done, now)
        computed, elapsed = done - self.first[0], now - self.first[1]
        rate = computed / elapsed if computed and elapsed > 0 else 0.0
        eta = f"ETA {_clock((total - done) / rate)}" if rate > 0 else "ETA —"
        filled = int(30 * done / total) if total else 30
        last = f"  last: {row['status']}" if row else ""
        return (f"study [{'#' * filled}{'.' * (30 - filled)}] {done}/{total}  "
                f"{rate * 60:.3g}/min  {eta}{last}")

    def __call__(self, done: int, total: int, row: dict | None) -> None:
        if not self.active:
            return
        text = self.line(done, total, row, time.perf_counter())
        self.stream.write("\r" + text.ljust(100)[:100])
        if done >= total:
            self.stream.write("\r" + " " * 100 + "\r")
        self.stream.flush()


def _clock(seconds: float) -> str:
    seconds = round(seconds)
    hours, rest = divmod(seconds, 3600)
    return f"{hours}:{rest // 60:02d}:{rest % 60:02d}" if hours else f"{rest // 60}:{rest % 60:02d}"


def _cmd_study(args: argparse.Namespace) -> int:
    from coordspace.study.engines import open_executor
    from coordspace.study.folder import best_text
    from coordspace.study.run import run_study
    from coordspace.study.spec import load_study

    study = load_study(args.study, force=args.force)
    # --scheduler, then --workers alone (local processes), then the study's address
    local = args.workers is not None and not args.dask
    scheduler = args.scheduler or (None if local else study.address)
    out = Path(args.output)
    try:
        with open_executor(workers=args.workers, scheduler=scheduler,
                           dask=args.dask) as executor:
            result = run_study(study, executor, directory=out, progress=StudyProgress())
    except KeyboardInterrupt:
        print(f"coordspace: interrupted; the finished variants are stored in {out}: run the "
              "same command again to continue", file=sys.stderr)
        return EXIT_INTERRUPTED
    resumed = result.total - result.computed
    print(f"{result.total} variants ({result.computed} computed, {resumed} resumed from {out})")
    print(best_text(result))
    print(f"wrote {out / 'results.csv'}, {out / 'results.parquet'}, {out / 'heatmap.png'}, "
          f"{out / 'best.md'}")
    return 0


def _workers(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be an integer ≥ 1, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be an integer ≥ 1, got {value}")
    return value


def add_study_parser(sub, force) -> None:
    """Add ``study`` to the ``coordspace`` subcommands (``force``: adds --force, --debug)."""
    study = sub.add_parser("study", help="plan every variant of a cell layout study "
                                         "(resumable; local processes or Dask)")
    study.add_argument("study", help="study file (YAML): scenario, vary, combine")
    study.add_argument("-o", "--output", default="coordspace-study",
                       help="study folder (default: ./coordspace-study/); run again with the "
                            "same folder to continue an interrupted study")
    engine = study.add_mutually_exclusive_group()
    study.add_argument("--workers", type=_workers, default=None,
                       help="local worker processes (default: serial); with --dask, the "
                            "LocalCluster's workers")
    engine.add_argument("--scheduler", metavar="ADDRESS", default=None,
                        help="a running Dask scheduler, e.g. tcp://host:8786 (default: the "
                             "study file's address)")
    engine.add_argument("--dask", action="store_true",
                        help="start a Dask LocalCluster (needs pip install 'coordspace[dask]')")
    force(study)
    study.set_defaults(func=_cmd_study)
