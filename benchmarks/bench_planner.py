"""Planner benchmark: the planner against the exact optimum of each passing order (issue 12 part 6).

Scenes come from :mod:`coordspace.scenes`: seeded two-SCARA scenes with one collision
component ("single", straight paths crossing once) and with several ("multi", S curves,
zig-zags of 3–5 waypoints and wide arcs crossing the other path twice or more). The scene of
kind k and seed s is ``random_scene(s, k)``, i.e. the scenes of ``scenes(count, k, seed)``,
drawn one seed at a time so that a seed that yields no scene is a failure, not a crash.

For each scene ``coordspace.planning.plan`` runs once (after one untimed warm-up plan that
compiles the kernels) and the benchmark records:

- the planner's makespan [s] (``PlanResult.best``) and which candidate won (its note);
- the best pure-order makespan [s]: the least-delay motion of the faster pure passing order
  (``PlanResult.orders``; an order shown impossible or left uncertified does not count), and
  the smaller of the orders' lower bounds (the exact optimum of the faster order, to the
  bracket of Δ*, ``docs/optimality.md``);
- ``PlanResult.optimum_bound`` [s], the best proven lower bound of every coordination: the
  smaller of the two orders' lower bounds for one component, the relaxation over the order
  assignments for several;
- the best mixed-order (waits at rest points) makespan, from ``PlanResult.mixed``
  (:func:`_mixed_figures`);
- the planning time [s] (``PlanResult.planning_time``), and whether the planned trajectory
  passes the continuous-time audit.

It prints one row per scene (ratios as planner / reference − 1, relative), per group the median
and worst of each ratio, the median and largest planning time and the failures (an exception
is printed as its class and message and counted; the benchmark goes on), then the targets of
issue 12 part 6, each PASS, FAIL or n/a:

- single: (planner − least order lower bound) / least order lower bound ≤ 1e-4 on every scene;
- multi: never slower than the best pure order (a start delay is a wait at a rest point);
  never slower than the best waits-at-rest-points motion; within 1 % of the lower bound
  (``optimum_bound``); strictly faster than every pure order wherever a mixed order is
  faster (from ``PlanResult.mixed``);
- median planning time ≤ 1 s per group (the target is for two cores; the cores this process
  may use are printed).

Run: python benchmarks/bench_planner.py [--single 50] [--multi 30] [--seed 2026] [--quick]
[--verify] (``--quick``: 5 single and 3 multi scenes, a smoke run, ~10 s; the defaults took
~70 s on two cores with warm numba caches, ~2.5 minutes on a cold one; ``--verify`` also
writes each plan as ``coordspace plan`` does and runs ``coordspace verify`` on it).
"""

from __future__ import annotations

import argparse
import logging
import math
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path
from typing import NamedTuple

import yaml

from coordspace.io import scenario_from_dict
from coordspace.io.scenario_mapping import scenario_mapping
from coordspace.planning import plan
from coordspace.planning.delay import LeastDelay
from coordspace.scenes import random_scene
from coordspace.verify import verify_plan
from coordspace.workflow import plan_scenario, write_plan_folder

#: Single component: planner within this of the faster order's exact optimum (relative).
SINGLE_TOLERANCE = 1e-4
#: Multi component: planner within this of the lower bound (relative).
BOUND_TOLERANCE = 0.01
#: Median planning time target [s].
TIME_TARGET = 1.0
#: Relative slack of "never slower than" and "strictly faster than" (timing round-off).
SAME = 1e-6
#: Scenes of ``--quick``: (single, multi).
QUICK = (5, 3)


class MixedFigures(NamedTuple):
    """The best mixed-order motion of a scene (waits at rest points).

    Attributes:
        makespan: Its makespan [s].
        lower_bound: The lower bound of the mixed orders from the method's relaxation [s].
    """

    makespan: float
    lower_bound: float


class Record(NamedTuple):
    """One scene's figures (all times in s; ``nan`` where not computed).

    Attributes:
        label: The scene's label, e.g. ``"multi-3wp-s2031"``.
        kind: ``"single"`` or ``"multi"``.
        components: Collision components of its coordination space (0 where no scene).
        makespan: The planner's makespan.
        best_pure: Makespan of the faster certified pure order (inf where none).
        pure_bound: The smaller lower bound of the certified pure orders (inf where none).
        optimum_bound: ``PlanResult.optimum_bound``.
        planning_time: ``PlanResult.planning_time``.
        winner: The winning candidate's note (``PlanResult.best.note``).
        audit_passed: Whether the planned trajectory passes the continuous-time audit.
        mixed: The best mixed-order figures, None while the planner has none.
        warnings: The messages coordspace logged at WARNING or above while planning it.
        verified: With ``--verify``: "passed", or why the written plan fails
            ``coordspace verify``; None without.
        error: ``"Class: message"`` of the exception that stopped the scene, else None.
    """

    label: str
    kind: str
    components: int
    makespan: float = math.nan
    best_pure: float = math.nan
    pure_bound: float = math.nan
    optimum_bound: float = math.nan
    planning_time: float = math.nan
    winner: str = ""
    audit_passed: bool = False
    mixed: MixedFigures | None = None
    warnings: tuple[str, ...] = ()
    verified: str | None = None
    error: str | None = None

    @property
    def vs_pure(self) -> float:
        """planner / best pure-order makespan − 1 (nan where no pure order is certified)."""
        return self.makespan / self.best_pure - 1.0 if math.isfinite(self.best_pure) else math.nan

    @property
    def vs_pure_bound(self) -> float:
        """(planner − least order lower bound) / least order lower bound (nan where none)."""
        b = self.pure_bound
        return (self.makespan - b) / b if math.isfinite(b) else math.nan

    @property
    def vs_bound(self) -> float:
        """planner / optimum_bound − 1."""
        return self.makespan / self.optimum_bound - 1.0


def _mixed_figures(result) -> MixedFigures | None:
    """The best mixed-order (waits at rest points) makespan and the bound of every order [s].

    From ``PlanResult.mixed`` (scenes with two or more components); None without it or
    where no assignment admits a waits motion.
    """
    mixed = result.mixed
    if mixed is None or mixed.best is None:
        return None
    return MixedFigures(mixed.best.makespan, result.optimum_bound)


class _Collector(logging.Handler):
    """Keeps coordspace's log warnings (printed with the summary, not across the table)."""

    def __init__(self):
        super().__init__(logging.WARNING)
        self.messages: list[str] = []

    def emit(self, record: logging.LogRecord) -> None:
        self.messages.append(" ".join(record.getMessage().split()))

    def take(self) -> tuple[str, ...]:
        out, self.messages = tuple(self.messages), []
        return out


_LOG = _Collector()


def _winner(result) -> str:
    """The winning candidate's note, or the name of the baseline along the same curve."""
    best = result.best
    if best.note:
        return best.note
    same = [b.method for b in result.baselines if b.curve is not None and b.curve is best.curve]
    return same[0] if same else "(no note)"


def _pure_figures(result) -> tuple[float, float]:
    """(best makespan, least lower bound) [s] of the certified pure orders (inf where none)."""
    found = [o for o in result.orders if isinstance(o, LeastDelay)]
    return (min((o.makespan for o in found), default=math.inf),
            min((o.lower_bound for o in found), default=math.inf))


def _error(exc: BaseException) -> str:
    return f"{type(exc).__name__}: {' '.join(str(exc).split())[:200]}"


def _verified(scene) -> str:
    """Plan ``scene`` the user's way (scenario file, workflow, plan folder) and verify it.

    Returns "passed" or the verifier's reasons.
    """
    text = yaml.safe_dump(scenario_mapping(scene.scenario))
    scenario = scenario_from_dict(yaml.safe_load(text))
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp) / "plan"
        write_plan_folder(plan_scenario(scenario), folder, scenario_text=text, figures=False)
        report = verify_plan(folder, require_manifest=True)
    return "passed" if report.passed else "; ".join(report.reasons)


def _run(kind: str, seed: int, verify: bool = False) -> Record:
    """The record of the scene of ``kind`` drawn from ``seed``; failures are recorded."""
    _LOG.take()  # drop what the scene's draw logged
    try:
        scene = random_scene(seed, kind)
    except Exception as exc:  # a benchmark reports, never crashes
        return Record(f"{kind}-?-s{seed}", kind, 0, error=_error(exc))
    try:
        result = plan(scene.scenario)
        best_pure, pure_bound = _pure_figures(result)
        record = Record(scene.label, kind, scene.components, result.best.makespan, best_pure,
                        pure_bound, result.optimum_bound, result.planning_time,
                        _winner(result), bool(result.best.trajectory.audit().passed),
                        _mixed_figures(result), _LOG.take())
        return record._replace(verified=_verified(scene)) if verify else record
    except Exception as exc:
        return Record(scene.label, kind, scene.components, warnings=_LOG.take(),
                      error=_error(exc))


def _rel(value: float, width: int = 11) -> str:
    return f"{value:>+{width}.2e}" if math.isfinite(value) else f"{'—':>{width}}"


def _secs(value: float, width: int = 9) -> str:
    return f"{value:>{width}.4f}" if math.isfinite(value) else f"{'—':>{width}}"


HEADER = (f"{'scene':<20}{'comp':>5}{'planner':>9}{'pure':>9}{'mixed':>9}{'vs pure':>9}"
          f"{'vs lb':>9}{'time':>7}  winner")


def _row(r: Record) -> str:
    if r.error:
        return f"{r.label:<20}{r.components:>5}  FAILED {r.error}"
    mixed = r.mixed.makespan if r.mixed else math.nan
    audit = "" if r.audit_passed else "  [fails its audit]"
    audit += f"  [{len(r.warnings)} warning(s)]" if r.warnings else ""
    audit += f"  [verify: {r.verified}]" if r.verified not in (None, "passed") else ""
    return (f"{r.label:<20}{r.components:>5}{_secs(r.makespan)}{_secs(r.best_pure)}"
            f"{_secs(mixed)}{_rel(r.vs_pure)}{_rel(r.vs_bound)}{r.planning_time:>7.3f}  "
            f"{r.winner}{audit}")


def _stats(values: list[float]) -> str:
    v = [x for x in values if math.isfinite(x)]
    if not v:
        return "—"
    return f"median {statistics.median(v):+.3e}, worst {max(v):+.3e} (n = {len(v)})"


def _summary(kind: str, records: list[Record]) -> None:
    ok = [r for r in records if not r.error]
    failed = [r for r in records if r.error]
    print(f"{kind}: {len(ok)} planned, {len(failed)} failed")
    if ok:
        times = [r.planning_time for r in ok]
        print(f"  planner / best pure order − 1:  {_stats([r.vs_pure for r in ok])}")
        print(f"  planner / optimum_bound − 1:    {_stats([r.vs_bound for r in ok])}")
        print(f"  (planner − least order bound) / bound: "
              f"{_stats([r.vs_pure_bound for r in ok])}")
        if any(r.mixed for r in ok):
            print(f"  planner / best mixed − 1:       "
                  f"{_stats([r.makespan / r.mixed.makespan - 1 for r in ok if r.mixed])}")
        print(f"  planning time: median {statistics.median(times):.3f} s, "
              f"max {max(times):.3f} s")
        pure = [r for r in ok if math.isfinite(r.best_pure)]
        print(f"  no certified pure order: {len(ok) - len(pure)}; faster than the best "
              f"certified pure order: {sum(r.makespan < r.best_pure * (1 - SAME) for r in pure)}; "
              f"failing the audit: {sum(not r.audit_passed for r in ok)}")
    for r in failed:
        print(f"  failure {r.label}: {r.error}")
    for r in records:
        for message in r.warnings:
            short = message if len(message) <= 240 else f"{message[:100]} … {message[-130:]}"
            print(f"  warning {r.label}: {short}")


def _verdict(passed: bool | None, detail: str) -> str:
    word = "n/a" if passed is None else ("PASS" if passed else "FAIL")
    return f"{word:<5}{detail}"


def _single_targets(records: list[Record]) -> list[str]:
    if not records:
        return [_verdict(None, "single: n/a (no scenes)")]
    ok = [r for r in records if not r.error]
    gaps = [r.vs_pure_bound for r in ok]
    bad = [r.label for r, g in zip(ok, gaps, strict=True) if not g <= SINGLE_TOLERANCE]
    worst = max((g for g in gaps if math.isfinite(g)), default=math.nan)
    return [_verdict(not bad and len(ok) == len(records),
                     f"single: within {SINGLE_TOLERANCE:.0e} relative of the order's exact "
                     f"optimum on every scene (worst {worst:.3g}; "
                     f"{len(bad) + len(records) - len(ok)} of {len(records)} missed"
                     + (f": {', '.join(bad[:8])}{' …' if len(bad) > 8 else ''})" if bad
                        else ")"))]


def _multi_targets(records: list[Record]) -> list[str]:
    if not records:
        return [_verdict(None, "multi: n/a (no scenes)")]
    ok = [r for r in records if not r.error]
    complete = bool(records) and len(ok) == len(records)
    slower = [r.label for r in ok if r.makespan > r.best_pure * (1 + SAME)]
    far = [r.label for r in ok if not r.vs_bound <= BOUND_TOLERANCE]
    lines = [
        _verdict(complete and not slower, f"multi: never slower than the best pure order "
                 f"({len(slower)} slower{': ' + ', '.join(slower[:8]) if slower else ''})"),
    ]
    mixed = [r for r in ok if r.mixed]
    if len(mixed) < len(ok) or not ok:
        lines.append(_verdict(None, "multi: never slower than the best waits-at-rest-points "
                              "motion: n/a (no mixed-order planner)"))
    else:
        waits = [r.label for r in ok if r.makespan > r.mixed.makespan * (1 + SAME)]
        lines.append(_verdict(complete and not waits, f"multi: never slower than the best "
                              f"waits-at-rest-points motion ({len(waits)} slower)"))
    worst = max((r.vs_bound for r in ok), default=math.nan)
    lines.append(_verdict(complete and not far, f"multi: within {BOUND_TOLERANCE:.0%} of the "
                          f"lower bound (optimum_bound; worst {worst:+.3e}, "
                          f"{len(far)} beyond)"))
    if len(mixed) < len(ok) or not ok:
        lines.append(_verdict(None, "multi: strictly better than every pure order wherever a "
                              "mixed order is faster: n/a (no mixed-order planner)"))
    else:
        where = [r for r in ok if r.mixed.makespan < r.best_pure * (1 - SAME)]
        missed = [r.label for r in where if not r.makespan < r.best_pure * (1 - SAME)]
        lines.append(_verdict(complete and not missed, f"multi: strictly better than every "
                              f"pure order wherever a mixed order is faster ({len(where)} "
                              f"scenes, {len(missed)} missed)"))
    return lines


def _time_target(kind: str, records: list[Record], cores: int) -> str:
    times = [r.planning_time for r in records if not r.error]
    if not times:
        return _verdict(None, f"{kind}: median planning time: n/a (nothing planned)")
    median = statistics.median(times)
    return _verdict(median <= TIME_TARGET, f"{kind}: median planning time ≤ {TIME_TARGET:g} s "
                    f"(two cores; {cores} here): {median:.3f} s")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--single", type=int, default=50, help="single-component scenes")
    parser.add_argument("--multi", type=int, default=30, help="multi-component scenes")
    parser.add_argument("--seed", type=int, default=2026, help="seed of each group's first scene")
    parser.add_argument("--verify", action="store_true",
                        help="also write each plan the user's way and run coordspace verify on it")
    parser.add_argument("--quick", action="store_true",
                        help=f"smoke run: {QUICK[0]} single and {QUICK[1]} multi scenes")
    args = parser.parse_args(argv)
    root = logging.getLogger("coordspace")
    root.addHandler(_LOG)
    root.propagate = False  # the warnings go with the summary
    counts = {"single": args.single, "multi": args.multi}
    if args.quick:
        counts = dict(zip(counts, QUICK, strict=True))
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    t0 = time.perf_counter()
    try:  # compile the kernels and warm the caches outside the timings
        plan(random_scene(args.seed, "single").scenario)
    except Exception as exc:
        print(f"warm-up failed: {_error(exc)}")
    print(f"warm-up {time.perf_counter() - t0:.1f} s; seed {args.seed}; {cores} cores")
    print("times in s; vs pure = planner / best pure order − 1, vs lb = planner / "
          "optimum_bound − 1 (relative)")
    groups: dict[str, list[Record]] = {}
    for kind, count in counts.items():
        print(f"\n{kind} ({count} scenes)\n{HEADER}")
        groups[kind] = []
        for i in range(count):
            groups[kind].append(_run(kind, args.seed + i, args.verify))
            print(_row(groups[kind][-1]), flush=True)
    print()
    for kind, records in groups.items():
        _summary(kind, records)
    print("\ntargets (issue 12 part 6):")
    lines = _single_targets(groups["single"]) + _multi_targets(groups["multi"])
    lines += [_time_target(kind, records, cores) for kind, records in groups.items()]
    if args.verify:
        done = [r for records in groups.values() for r in records if r.verified is not None]
        bad = [r.label for r in done if r.verified != "passed"]
        lines.append(_verdict(not bad and bool(done),
                              f"every planned motion passes coordspace verify ({len(done)} "
                              f"written and verified, {len(bad)} failed"
                              + (f": {', '.join(bad)})" if bad else ")")))
    for line in lines:
        print(f"  {line}")
    print(f"\ntotal {time.perf_counter() - t0:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
