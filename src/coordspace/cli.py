"""Command-line interface: a thin argparse layer over the library.

A user's mistake (bad scenario, unreachable path, ...) prints one line on stderr and exits
with code 2; anything else escaping is a bug and shows its traceback.
"""

from __future__ import annotations

import argparse
import sys
import textwrap
from collections.abc import Sequence
from pathlib import Path

from coordspace import __version__
from coordspace import cli_outputs as outputs
from coordspace.exceptions import CoordspaceError

__all__ = ["main"]

EXIT_USER_ERROR = 2


def _cmd_check(args: argparse.Namespace) -> int:
    from coordspace.io import load_scenario
    from coordspace.io.summary import scenario_summary

    scenario = load_scenario(args.scenario)
    print(scenario_summary(scenario))
    print("ok: the scenario is valid")
    return 0


def _cmd_map(args: argparse.Namespace) -> int:
    import matplotlib

    matplotlib.use("Agg")
    from coordspace.cspace.analysis import map_coordination_space
    from coordspace.io import load_scenario

    scenario = load_scenario(args.scenario)
    cmap = map_coordination_space(scenario, resolution=args.resolution,
                                  progress=_ProgressBar("mapping"))
    print("\n".join(outputs.map_report(cmap)))
    gl1 = outputs.gl1_or_none(scenario, args.resolution)
    if gl1 is not None:
        print(f"  GL1 (the paper's analytic method, end links only, d0 = 0): region "
              f"{gl1.area * 100:.2f}% of CS in {gl1.elapsed * 1000:.1f} ms")
    written = outputs.write_map_outputs(cmap, Path(args.output), {"s2 = s1": lambda x: (x, x)}, gl1)
    print("wrote " + ", ".join(str(p) for p in written))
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
    from coordspace.timing import CoordinationCurve

    scenario = load_scenario(args.scenario)
    c = scenario.coordination
    out = Path(args.output)
    if c.curve is None:
        result, planned = outputs.auto_plan(scenario, args.gridpoints or c.gridpoints,
                                             _ProgressBar("planning"))
        comparison = [outputs.write_comparison(out / "comparison.csv", planned)]
    else:
        curve = CoordinationCurve.from_expression(c.curve)
        method = args.method or c.method
        result = outputs.plan_along(scenario, curve, method, args.gridpoints or c.gridpoints)
        comparison = []
    print("\n".join(outputs.plan_report(*result)))
    from coordspace.io.atomic import write_text

    out.mkdir(parents=True, exist_ok=True)
    # the plan folder carries its scenario, so that it can be verified on its own
    write_text(out / "scenario.yaml", Path(args.scenario).read_text(encoding="utf-8"))
    written = comparison + outputs.write_plan_outputs(*result, out, args.rate)
    print("wrote " + ", ".join(str(p) for p in written))
    return 0


def _cmd_verify(args: argparse.Namespace) -> int:
    from coordspace.verify import verify_plan

    report = verify_plan(args.directory, progress=_ProgressBar("verifying"))
    print("\n".join(report.lines()))
    if not report.passed:
        print(f"coordspace: verification failed: {'; '.join(report.reasons)}", file=sys.stderr)
        return 1
    return 0


def _cmd_animate(args: argparse.Namespace) -> int:
    from coordspace.viz.animation import animate_plan_folder, save_animation

    directory = Path(args.directory)
    target = Path(args.output) if args.output else directory / "animation.gif"
    save_animation(animate_plan_folder(directory, fps=args.fps), target, dpi=args.dpi)
    print(f"wrote {target}")
    return 0


def _cmd_report(args: argparse.Namespace) -> int:
    from coordspace.viz.report import build_report

    path = build_report(args.scenario, Path(args.output), progress=_ProgressBar("report"))
    print(f"wrote {path}")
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
    outputs.save_figure(fig, out / "workspace.png")
    plt.close(fig)
    print(f"wrote {out / 'scenario.yaml'} and {out / 'workspace.png'}")

    from coordspace.cspace.analysis import map_coordination_space
    from coordspace.cspace.certify import clearance_along

    cmap = map_coordination_space(scenario, resolution=400)
    print("\n".join(outputs.map_report(cmap)))
    curves = {"s2 = s1 (straight)": lambda x: (x, x), "s2 = s1² (the paper's)": lambda x: (x, x**2)}
    for label, curve in curves.items():
        c = clearance_along(cmap.space, curve)
        verdict = ("certified clear" if c.is_clear(scenario.safety_margin)
                   else "collides" if c.sampled_minimum <= scenario.safety_margin
                   else "not certified")
        print(f"  along {label}: minimum distance {c.sampled_minimum * 1000:.2f} mm at "
              f"s1 = {c.s1:.4f}, s2 = {c.s2:.4f}; certified lower bound "
              f"{c.lower_bound * 1000:.2f} mm: {verdict}")
    from coordspace.cspace.gl1_compare import compare_methods

    print("the paper's analytic method GL1 (end links as segments, d0 = 0) against the exact "
          "end-link intersection region, 400 × 400 cells:")
    print(textwrap.indent(compare_methods(scenario, resolution=400, repeats=1).table(), "  "))
    print(f"  the exact map (every link pair, capsule radii, d0 = {scenario.safety_margin:g} m) "
          f"has {cmap.distance_map.collision_fraction * 100:.2f}% of CS in collision: GL1 sees "
          "end-link intersections only")
    written = outputs.write_map_outputs(cmap, out, curves, outputs.gl1_or_none(scenario, 400))
    print("wrote " + ", ".join(str(p) for p in written))

    from coordspace.timing import CoordinationCurve

    paper = outputs.plan_along(scenario, CoordinationCurve.from_expression("s1**2"), "auto", 1000)
    print("\n".join(outputs.plan_report(*paper)))
    print("the planner (coordination: auto) beside the paper's s2 = s1²:")
    result, planned = outputs.auto_plan(scenario, 1000, _ProgressBar("planning"))
    print("\n".join(outputs.plan_report(*result)))
    written = [outputs.write_comparison(out / "comparison.csv", planned)]
    written += outputs.write_plan_outputs(*result, out, 1000.0)
    print("wrote " + ", ".join(str(p) for p in written))

    from coordspace.viz.animation import animate_plan_folder, save_animation
    from coordspace.viz.report import build_report

    save_animation(animate_plan_folder(out), out / "animation.gif")
    report = build_report(source, out, progress=_ProgressBar("report"))
    print(f"wrote {out / 'animation.gif'}")
    print(f"the report is at {report.resolve()}")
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
    cmap = sub.add_parser("map", help="map the coordination space of a scenario")
    cmap.add_argument("scenario", help="scenario file (YAML)")
    cmap.add_argument("-o", "--output", default="coordspace-map", help="output folder")
    cmap.add_argument("--resolution", type=_resolution, default=400,
                      help="grid points per axis (default 400)")
    cmap.set_defaults(func=_cmd_map)
    plan = sub.add_parser("plan", help="minimum-time trajectory along the scenario's curve")
    plan.add_argument("scenario", help="scenario file (YAML)")
    plan.add_argument("-o", "--output", default="coordspace-plan", help="output folder")
    plan.add_argument("--method", choices=("auto", "reachability", "integration",
                                           "dynamic_programming"),
                      help="time-scaling method (default: the scenario's, else auto)")
    plan.add_argument("--gridpoints", type=_resolution, help="knots of the σ grid")
    plan.add_argument("--rate", type=_rate, default=1000.0,
                      help="export sample rate [Hz] (default 1000)")
    plan.set_defaults(func=_cmd_plan)
    anim = sub.add_parser("animate", help="animate a plan folder (scenario.yaml + trajectory.csv)")
    anim.add_argument("directory", help="plan folder written by 'coordspace plan'")
    anim.add_argument("-o", "--output",
                      help="output file, .gif or .mp4 (default: DIR/animation.gif)")
    anim.add_argument("--fps", type=_rate, default=30.0, help="frames per second (default 30)")
    anim.add_argument("--dpi", type=_rate, default=80.0, help="resolution (default 80)")
    anim.set_defaults(func=_cmd_animate)
    report = sub.add_parser("report", help="one self-contained HTML report of a scenario")
    report.add_argument("scenario", help="scenario file (YAML)")
    report.add_argument("-o", "--output", default="coordspace-report", help="output folder")
    report.set_defaults(func=_cmd_report)
    verify = sub.add_parser("verify", help="re-check an exported plan against its scenario")
    verify.add_argument("directory", help="a plan folder written by 'coordspace plan'")
    verify.set_defaults(func=_cmd_verify)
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

