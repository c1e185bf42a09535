"""What the planner returns: candidates, the comparison rows, the result and its bounds."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from coordspace.exceptions import DelayError
from coordspace.planning.delay import LeastDelay
from coordspace.planning.mixed import MixedOrders
from coordspace.timing import CoordinationCurve, Trajectory

__all__ = ["ComparisonRow", "PlanCandidate", "PlanResult"]


@dataclass(frozen=True)
class PlanCandidate:
    """One way of coordinating the robots, with its figures.

    Attributes:
        method: e.g. "planner", "straight s2 = s1", "delay (robot 1 first)".
        makespan: Time until both robots have arrived [s] (inf when it failed).
        clearance: Certified lower bound of the clearance along it [m] (nan when failed).
        planning_time: Time spent computing it [s].
        curve: Its coordination curve (None for a failure).
        trajectory: Its time-scaled trajectory pair, where one was computed.
        note: Why it failed, or how it was obtained.
    """

    method: str
    makespan: float
    clearance: float
    planning_time: float
    curve: CoordinationCurve | None = None
    trajectory: Trajectory | None = field(default=None, repr=False)
    note: str = ""

    @property
    def feasible(self) -> bool:
        """Whether it gives a collision-free motion."""
        return math.isfinite(self.makespan)


@dataclass(frozen=True)
class ComparisonRow:
    """One row of the comparison table (``comparison.csv``): a method and how it fares.

    Attributes:
        method: The planner or baseline's name.
        makespan_s: Its makespan [s] (inf: no collision-free motion).
        gap_to_lower_bound: makespan / T_lb − 1 (a fraction).
        min_clearance_m: Certified minimum clearance along its curve [m].
        planning_time_s: Wall time it took [s].
        note: Why it failed, or a remark ("" if none).
    """

    method: str
    makespan_s: float
    gap_to_lower_bound: float
    min_clearance_m: float
    planning_time_s: float
    note: str = ""

    def as_dict(self) -> dict:
        """The row as a mapping of its field names (the CSV's columns)."""
        return dict(self.__dict__)


@dataclass(frozen=True)
class PlanResult:
    """The planner's answer.

    Attributes:
        best: The chosen (fastest certified) candidate; its trajectory is set.
        baselines: The baselines, in a fixed order.
        lower_bound: T_lb = max(T1*, T2*) [s].
        solo_durations: (T1*, T2*) [s].
        coordination_map: The mapped coordination space.
        planning_time: Total wall time [s].
        orders: Per pure passing order (index: the robot that passes every component
            first) its least delay (:class:`~coordspace.planning.delay.LeastDelay`), or the
            :class:`~coordspace.exceptions.DelayError` that shows the order impossible
            (``certified`` False) or its delay uncertifiable (``docs/optimality.md``).
        mixed: With two or more components, every order assignment's waits-at-rest-points
            motion and the relaxation bounds (:mod:`coordspace.planning.mixed`); else None.
    """

    best: PlanCandidate
    baselines: tuple[PlanCandidate, ...]
    lower_bound: float
    solo_durations: tuple[float, float]
    coordination_map: object = field(repr=False)
    planning_time: float = 0.0
    orders: tuple[LeastDelay | DelayError | None, LeastDelay | DelayError | None] = (None, None)
    mixed: MixedOrders | None = None

    @property
    def optimum_bound(self) -> float:
        """The best proven lower bound of every coordination's makespan [s].

        With one collision component every collision-free coordination passes it in one of
        the two pure orders, whose optimum is the least delay: the bound is the smaller of
        the two orders' lower bounds, an order shown impossible counting as infinite. With
        several, the least relaxation bound over the order assignments
        (:meth:`~coordspace.planning.mixed.MixedOrders.lower_bound`), the pure ones
        tightened by the least delays'. Never below T_lb = max(T1*, T2*).
        """
        pure = []
        for order in self.orders:
            if isinstance(order, LeastDelay):
                pure.append(order.lower_bound)
            elif isinstance(order, DelayError) and not order.certified:
                pure.append(math.inf)  # shown impossible
            else:
                pure.append(-math.inf)  # undecided: no claim
        if self.mixed is not None:
            bound = self.mixed.lower_bound((max(pure[0], 0.0), max(pure[1], 0.0)))
            return self.lower_bound if math.isnan(bound) else max(self.lower_bound, bound)
        if len(self.coordination_map.components) != 1:
            return self.lower_bound
        return max(self.lower_bound, min(pure))

    @property
    def gap(self) -> float:
        """best makespan / T_lb − 1."""
        return self.best.makespan / self.lower_bound - 1.0

    @property
    def rows(self) -> tuple[ComparisonRow, ...]:
        """The comparison table: the planner first, then every baseline."""
        return tuple(ComparisonRow(c.method, c.makespan, c.makespan / self.lower_bound - 1.0,
                                   c.clearance, c.planning_time, c.note)
                     for c in (self.best, *self.baselines))

    def table(self) -> str:
        """A plain-text comparison table."""
        lines = [f"{'method':<28}{'makespan s':>12}{'gap to T_lb':>13}{'clearance mm':>14}"
                 f"{'time s':>9}"]
        for row in self.rows:
            ok = math.isfinite(row.makespan_s)
            lines.append(
                f"{row.method:<28}"
                + (f"{row.makespan_s:>12.4f}{row.gap_to_lower_bound * 100:>12.2f}%"
                   f"{row.min_clearance_m * 1000:>14.2f}" if ok else f"{'—':>12}{'—':>13}"
                   f"{'—':>14}")
                + f"{row.planning_time_s:>9.3f}" + (f"  ({row.note})" if row.note else ""))
        t1, t2 = self.solo_durations
        lines.append(f"lower bound T_lb = max(T1*, T2*) = {self.lower_bound:.4f} s "
                     f"(T1* = {t1:.4f} s, T2* = {t2:.4f} s)")
        return "\n".join(lines)
