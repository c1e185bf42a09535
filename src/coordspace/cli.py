"""Command-line interface: a thin argparse layer over the library.

A user's mistake (bad scenario, unreachable path, ...) prints one line on stderr and exits
with code 2; anything else escaping is a bug and shows its traceback.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

from coordspace import __version__
from coordspace.exceptions import CoordspaceError

__all__ = ["main"]

EXIT_USER_ERROR = 2


def _save_figure(fig, target: Path) -> Path:
    from coordspace.io.atomic import atomic_path

    with atomic_path(target) as tmp:
        fig.savefig(tmp, dpi=130, bbox_inches="tight")
    return target


def _cmd_check(args: argparse.Namespace) -> int:
    from coordspace.io import load_scenario
    from coordspace.io.summary import scenario_summary

    scenario = load_scenario(args.scenario)
    print(scenario_summary(scenario))
    print("ok: the scenario is valid")
    return 0


def _cmd_demo(args: argparse.Namespace) -> int:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from coordspace.io import demo_scenario_path, load_scenario
    from coordspace.io.atomic import write_text
    from coordspace.io.summary import scenario_summary
    from coordspace.viz import plot_workspace

    out = Path(args.output)
    source = demo_scenario_path()
    scenario = load_scenario(source)
    print("coordspace demo: two SCARA arms on crossing straight paths "
          "(a reconstruction of Lee & Bien's example)")
    print(scenario_summary(scenario))
    out.mkdir(parents=True, exist_ok=True)
    write_text(out / "scenario.yaml", source.read_text(encoding="utf-8"))
    fig, ax = plt.subplots(figsize=(6, 6))
    plot_workspace(scenario, positions=((0.0, 0.0), (1.0, 1.0)), ax=ax)
    _save_figure(fig, out / "workspace.png")
    plt.close(fig)
    print(f"wrote {out / 'scenario.yaml'} and {out / 'workspace.png'}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``coordspace``."""
    parser = argparse.ArgumentParser(
        prog="coordspace",
        description="Collision-free, minimum-time coordination of two robot arms.",
    )
    parser.add_argument("--version", action="version", version=f"coordspace {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    check = sub.add_parser("check", help="validate a scenario file and summarise each robot")
    check.add_argument("scenario", help="scenario file (YAML)")
    check.set_defaults(func=_cmd_check)
    demo = sub.add_parser("demo", help="run the embedded two-SCARA demo")
    demo.add_argument("-o", "--output", default="coordspace-demo",
                      help="output folder (default: ./coordspace-demo/)")
    demo.set_defaults(func=_cmd_demo)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except CoordspaceError as exc:
        message = " ".join(str(exc).split())
        print(f"coordspace: error: {message}", file=sys.stderr)
        return EXIT_USER_ERROR
    except OSError as exc:
        print(f"coordspace: error: {exc.strerror or exc}: {exc.filename or ''}".rstrip(": "),
              file=sys.stderr)
        return EXIT_USER_ERROR


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())

