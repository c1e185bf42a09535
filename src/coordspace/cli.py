"""Command-line interface: a thin argparse layer over the library.

Exit codes: 0 success; 1 a check failed (``verify``, ``report``); 2 a user's mistake (bad
scenario, unreachable path, a budget exceeded, ...: one line on stderr); 3 an internal error
(one line asking for a report; the traceback with ``--debug``); 130 interrupted (Ctrl-C),
143 terminated (SIGTERM). Output folders are written whole or not at all.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import signal
import sys
import traceback
from collections.abc import Sequence
from pathlib import Path

from coordspace import defaults
from coordspace._version import __version__
from coordspace.cli_study import add_study_parser
from coordspace.exceptions import CoordspaceError

__all__ = ["EXIT_CHECK_FAILED", "EXIT_INTERNAL_ERROR", "EXIT_USER_ERROR", "main"]

EXIT_CHECK_FAILED = 1
EXIT_USER_ERROR = 2
EXIT_INTERNAL_ERROR = 3
EXIT_INTERRUPTED = 130
EXIT_TERMINATED = 143
_REPORT_IT = "please report it to the coordspace developers with the output of --debug"

def _budget(args: argparse.Namespace):
    from coordspace.budget import Budget

    extra = {}
    if getattr(args, "max_duration", None) is not None:
        extra["max_duration_s"] = args.max_duration
    return Budget(force=bool(getattr(args, "force", False)), **extra)


def _written(folder: Path, files) -> str:
    return "wrote " + ", ".join(str(folder / Path(f).name) for f in files)


def _cmd_check(args: argparse.Namespace) -> int:
    from coordspace.io import load_scenario
    from coordspace.io.summary import scenario_summary

    scenario = load_scenario(args.scenario)
    print(scenario_summary(scenario))
    print("ok: the scenario is valid")
    return 0


def _cmd_models(args: argparse.Namespace) -> int:
    from coordspace.io.summary import models_summary

    print(models_summary())
    return 0


def _cmd_map(args: argparse.Namespace) -> int:
    import matplotlib

    matplotlib.use("Agg")
    from coordspace.cspace.analysis import map_coordination_space
    from coordspace.io import load_scenario
    from coordspace.io.plan_folder import staged_folder
    from coordspace.text import gl1_line, map_lines
    from coordspace.workflow import MAP_FIGURE_BYTES, gl1_region_or_note, write_map_files

    scenario = load_scenario(args.scenario)
    budget = _budget(args)
    cmap = map_coordination_space(scenario, resolution=args.resolution,
                                  progress=_ProgressBar("mapping"), budget=budget,
                                  check_npz=True, extra_bytes_per_cell=MAP_FIGURE_BYTES)
    print("\n".join(map_lines(cmap)))
    gl1, note = gl1_region_or_note(scenario, args.resolution)
    print(gl1_line(gl1, note))
    out = Path(args.output)
    with staged_folder(out) as folder:
        written = write_map_files(cmap, folder, {"s2 = s1": lambda x: (x, x)}, gl1)
    print(_written(out, written))
    return 0


class _ProgressBar:
    """A one-line progress bar on stderr (only when stderr is a terminal)."""

    def __init__(self, label: str):
        self.label = label
        self.active = sys.stderr.isatty()

    def __call__(self, fraction: float, message: str) -> None:
        if not self.active:
            return
        filled = int(30 * min(max(fraction, 0.0), 1.0))
        sys.stderr.write(f"\r{self.label} [{'#' * filled}{'.' * (30 - filled)}] "
                         f"{fraction * 100:3.0f}% {message[:40]:<40}")
        if fraction >= 1.0:
            sys.stderr.write("\r" + " " * 100 + "\r")
        sys.stderr.flush()


def _cmd_plan(args: argparse.Namespace) -> int:
    import matplotlib

    matplotlib.use("Agg")
    from coordspace.io import load_scenario
    from coordspace.text import plan_lines
    from coordspace.workflow import plan_scenario, write_plan_folder

    scenario = load_scenario(args.scenario)
    text = Path(args.scenario).read_text(encoding="utf-8")
    budget = _budget(args)
    outcome = plan_scenario(scenario, method=args.method, gridpoints=args.gridpoints,
                            budget=budget, progress=_ProgressBar("planning"))
    if outcome.planned is not None:
        print(outcome.planned.table())
    print("\n".join(plan_lines(outcome)))
    written = write_plan_folder(outcome, args.output, rate=args.rate, scenario_text=text,
                                budget=budget)
    print("wrote " + ", ".join(str(p) for p in written))
    return 0


def _cmd_verify(args: argparse.Namespace) -> int:
    from coordspace.io.plan_folder import FolderError, check_manifest
    from coordspace.verify import verify_plan

    sealed = not args.unsealed
    if sealed and Path(args.directory).is_dir():
        try:  # files that are not those of one run fail verification (exit 1)
            check_manifest(args.directory, required=("scenario.yaml", "trajectory.csv"))
        except FolderError as exc:
            print(f"coordspace: verification failed: {_one_line(exc)}", file=sys.stderr)
            return EXIT_CHECK_FAILED
    report = verify_plan(args.directory, progress=_ProgressBar("verifying"),
                         require_manifest=sealed)
    print("\n".join(report.lines()))
    if not report.passed:
        print(f"coordspace: verification failed: {'; '.join(report.reasons)}", file=sys.stderr)
        return EXIT_CHECK_FAILED
    return 0


def _cmd_animate(args: argparse.Namespace) -> int:
    from coordspace.workflow import animate_plan_folder, save_animation

    directory = Path(args.directory)
    target = Path(args.output) if args.output else directory / "animation.gif"
    budget = _budget(args)
    save_animation(animate_plan_folder(directory, fps=args.fps, budget=budget), target,
                   dpi=args.dpi, budget=budget)
    print(f"wrote {target}")
    return 0


def _cmd_report(args: argparse.Namespace) -> int:
    from coordspace.workflow import build_report

    result = build_report(args.scenario, Path(args.output), budget=_budget(args),
                          progress=_ProgressBar("report"))
    print(f"wrote {result.path}")
    print(f"checks passed {result.checks_passed} of {result.checks_total}")
    if not result.passed:
        print("coordspace: report: checks failed: " + "; ".join(result.failures),
              file=sys.stderr)
        return EXIT_CHECK_FAILED
    return 0


def _cmd_demo(args: argparse.Namespace) -> int:
    from coordspace.workflow.demo import run_demo

    out = args.output or ("coordspace-demo-3d" if args.three_d else "coordspace-demo")
    result = run_demo(Path(out), three_d=args.three_d, budget=_budget(args),
                      progress=_ProgressBar("demo"))
    if not result.passed:
        print("coordspace: demo: checks failed: " + "; ".join(result.failures),
              file=sys.stderr)
        return EXIT_CHECK_FAILED
    return 0


def _resolution(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be an integer ≥ 2, got {text!r}") from None
    if value < 2:
        raise argparse.ArgumentTypeError(f"must be an integer ≥ 2, got {value}")
    return value


def _rate(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number > 0 [Hz], got {text!r}") from None
    if not (value > 0 and value < float("inf")):
        raise argparse.ArgumentTypeError(f"must be a number > 0 [Hz], got {text}")
    return value


def _seconds(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number > 0 [s], got {text[:80]!r}") from None
    if not value > 0:
        raise argparse.ArgumentTypeError(f"must be a number > 0 [s], got {text[:80]}")
    return value


def _force(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--debug", action="store_true", default=argparse.SUPPRESS,
                        help="show the traceback of an internal error")
    parser.add_argument("--force", action="store_true",
                        help="go ahead above the memory (2 GB), output (200 MB) and duration "
                             "(600 s) budgets")


class _Parser(argparse.ArgumentParser):
    """argparse with one-line usage errors (exit 2)."""

    def error(self, message: str):
        self.exit(EXIT_USER_ERROR, f"{self.prog}: error: {_one_line(message)} (see "
                                   f"{self.prog} --help)\n")


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``coordspace``."""
    parser = _Parser(
        prog="coordspace",
        description="Collision-free, minimum-time coordination of two robot arms.",
        epilog="exit codes: 0 ok, 1 a check failed, 2 a user error, 3 an internal error, "
               "130 interrupted",
    )
    parser.add_argument("--version", action="version", version=f"coordspace {__version__}")
    parser.add_argument("--debug", action="store_true",
                        help="show the traceback of an internal error")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    check = sub.add_parser("check", help="validate a scenario file and summarise each robot")
    check.add_argument("scenario", help="scenario file (YAML)")
    check.add_argument("--debug", action="store_true", default=argparse.SUPPRESS,
                       help="show the traceback of an internal error")
    check.set_defaults(func=_cmd_check)
    models = sub.add_parser("models", help="list the bundled robot models and their URDF files")
    models.add_argument("--debug", action="store_true", default=argparse.SUPPRESS,
                        help="show the traceback of an internal error")
    models.set_defaults(func=_cmd_models)
    cmap = sub.add_parser("map", help="map the coordination space of a scenario")
    cmap.add_argument("scenario", help="scenario file (YAML)")
    cmap.add_argument("-o", "--output", default="coordspace-map",
                      help="output folder (default: ./coordspace-map/)")
    cmap.add_argument("--resolution", type=_resolution, default=defaults.MAP_RESOLUTION,
                      help=f"grid points per axis (default {defaults.MAP_RESOLUTION})")
    _force(cmap)
    cmap.set_defaults(func=_cmd_map)
    plan = sub.add_parser("plan", help="minimum-time trajectory along the scenario's curve")
    plan.add_argument("scenario", help="scenario file (YAML)")
    plan.add_argument("-o", "--output", default="coordspace-plan",
                      help="output folder (default: ./coordspace-plan/)")
    plan.add_argument("--method", choices=("auto", "reachability", "integration",
                                           "dynamic_programming"),
                      help="time-scaling method (default: the scenario's, else auto)")
    plan.add_argument("--gridpoints", type=_resolution, help="knots of the σ grid")
    plan.add_argument("--rate", type=_rate, default=defaults.EXPORT_RATE_HZ,
                      help=f"export sample rate [Hz] (default {defaults.EXPORT_RATE_HZ:g})")
    plan.add_argument("--max-duration", type=_seconds, default=None,
                      help="refuse plans longer than this [s] (default 600)")
    _force(plan)
    plan.set_defaults(func=_cmd_plan)
    anim = sub.add_parser("animate", help="animate a plan folder (scenario.yaml + trajectory.csv)")
    anim.add_argument("directory", help="plan folder written by 'coordspace plan'")
    anim.add_argument("-o", "--output",
                      help="output file, .gif or .mp4 (default: DIR/animation.gif)")
    anim.add_argument("--fps", type=_rate, default=30.0, help="frames per second (default 30)")
    anim.add_argument("--dpi", type=_rate, default=80.0, help="resolution (default 80)")
    _force(anim)
    anim.set_defaults(func=_cmd_animate)
    report = sub.add_parser("report", help="one self-contained HTML report of a scenario")
    report.add_argument("scenario", help="scenario file (YAML)")
    report.add_argument("-o", "--output", default="coordspace-report",
                        help="output folder (default: ./coordspace-report/)")
    report.add_argument("--max-duration", type=_seconds, default=None,
                        help="refuse plans longer than this [s] (default 600)")
    _force(report)
    report.set_defaults(func=_cmd_report)
    verify = sub.add_parser("verify", help="re-check an exported plan against its scenario")
    verify.add_argument("directory", help="a plan folder written by 'coordspace plan'")
    verify.add_argument("--unsealed", action="store_true",
                        help="verify a folder made by hand, without manifest.json (e.g. another "
                             "planner's trajectory.csv beside its scenario.yaml)")
    verify.add_argument("--debug", action="store_true", default=argparse.SUPPRESS,
                        help="show the traceback of an internal error")
    verify.set_defaults(func=_cmd_verify)
    demo = sub.add_parser("demo", help="run the embedded two-SCARA demo (--3d: two UR5e arms)")
    demo.add_argument("--3d", dest="three_d", action="store_true",
                      help="the 3-D demo: two UR5e arms from URDF on one table")
    demo.add_argument("-o", "--output", default=None,
                      help="output folder (default: ./coordspace-demo/, with --3d "
                           "./coordspace-demo-3d/)")
    _force(demo)
    demo.set_defaults(func=_cmd_demo)
    add_study_parser(sub, _force)
    return parser


class _QuietStdout:
    """stdout that goes quiet when its reader has gone (``coordspace plan … | head -1``).

    The work goes on and its files are written; what would have been printed is dropped.
    """

    def __init__(self, stream):
        self._stream = stream
        self.broken = False

    def write(self, text: str) -> int:
        if not self.broken:
            try:
                return self._stream.write(text)
            except BrokenPipeError:
                self._silence()
        return len(text)

    def flush(self) -> None:
        if not self.broken:
            try:
                self._stream.flush()
            except BrokenPipeError:
                self._silence()

    def _silence(self) -> None:
        self.broken = True
        with contextlib.suppress(OSError, ValueError):
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, self._stream.fileno())
            os.close(devnull)

    def __getattr__(self, name):
        return getattr(self._stream, name)


class _Terminated(BaseException):
    """SIGTERM arrived: unwinds like KeyboardInterrupt, so that temporaries are removed."""


def _on_sigterm(signum, frame):
    raise _Terminated


def _one_line(exc: BaseException, limit: int = 2000) -> str:
    text = " ".join(str(exc).split())
    return text if len(text) <= limit else text[: limit - 1] + "…"


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit code (see the module's notes)."""
    parser = build_parser()
    args = parser.parse_args(argv)
    stdout = sys.stdout
    quiet = _QuietStdout(stdout)
    sys.stdout = quiet
    previous = None
    with contextlib.suppress(ValueError):  # only the main thread may set signal handlers
        previous = signal.signal(signal.SIGTERM, _on_sigterm)
    try:
        return args.func(args)
    except CoordspaceError as exc:
        print(f"coordspace: error: {_one_line(exc)}", file=sys.stderr)
        return EXIT_USER_ERROR
    except BrokenPipeError:
        return 0 if quiet.broken else _internal(args, BrokenPipeError("broken pipe"))
    except OSError as exc:
        where = f": {exc.filename}" if exc.filename else ""
        print(f"coordspace: error: {exc.strerror or _one_line(exc)}{where}", file=sys.stderr)
        return EXIT_USER_ERROR
    except KeyboardInterrupt:
        print("coordspace: interrupted; nothing half-written was left behind", file=sys.stderr)
        return EXIT_INTERRUPTED
    except _Terminated:
        print("coordspace: terminated; nothing half-written was left behind", file=sys.stderr)
        return EXIT_TERMINATED
    except MemoryError:
        print("coordspace: error: out of memory; lower --resolution or --rate (the budget's "
              f"estimate missed this job: {_REPORT_IT})", file=sys.stderr)
        return EXIT_INTERNAL_ERROR
    except Exception as exc:
        return _internal(args, exc)
    finally:
        with contextlib.suppress(Exception):
            quiet.flush()
        sys.stdout = stdout
        if previous is not None:
            with contextlib.suppress(ValueError):
                signal.signal(signal.SIGTERM, previous)


def _internal(args: argparse.Namespace, exc: BaseException) -> int:
    if getattr(args, "debug", False):
        traceback.print_exception(exc, file=sys.stderr)
    print(f"coordspace: internal error: {type(exc).__name__}: {_one_line(exc, 200)}; "
          f"{_REPORT_IT}", file=sys.stderr)
    return EXIT_INTERNAL_ERROR


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
