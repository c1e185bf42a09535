"""What the planner returns: candidates, the comparison rows, the result and its bounds."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from coordspace.exceptions import DelayError
from coordspace.planning.delay import LeastDelay
from coordspace.planning.mixed import MixedOrders
from coordspace.timing import CoordinationCurve, Trajectory

__all__ = ["ComparisonRow", "PlanCandidate", "PlanResult", "optimum_bound", "pure_bounds"]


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
        lower_bound_s: A lower bound of the makespan in its class [s]: for the planner, of
            every coordination (:attr:`PlanResult.optimum_bound`); for a delay, of every
            motion of its pure order (inf: the order is impossible); nan where none is
            known.
    """

    method: str
    makespan_s: float
    gap_to_lower_bound: float
    min_clearance_m: float
    planning_time_s: float
    note: str = ""
    lower_bound_s: float = math.nan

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
        return optimum_bound(self.lower_bound, self.orders, self.mixed,
                             len(self.coordination_map.components))

    @property
    def gap(self) -> float:
        """best makespan / T_lb − 1."""
        return self.best.makespan / self.lower_bound - 1.0

    @property
    def rows(self) -> tuple[ComparisonRow, ...]:
        """The comparison table: the planner, every baseline, then each mixed order.

        A mixed order's row is its waits-at-rest-points motion, with the lower bound of the
        motions that pass the components in that order (its planning time is the mixed
        analysis's, shared by all: nan per row).
        """
        rows = [ComparisonRow(c.method, c.makespan, c.makespan / self.lower_bound - 1.0,
                              c.clearance, c.planning_time, c.note, self._class_bound(c))
                for c in (self.best, *self.baselines)]
        if self.mixed is not None:
            pure = self._pure_bounds()
            for found in self.mixed.assignments:
                orders = "/".join(str(r + 1) for r in found.leaders)
                rows.append(ComparisonRow(
                    f"waits (orders {orders})", found.makespan,
                    found.makespan / self.lower_bound - 1.0, found.clearance.lower_bound,
                    math.nan, "waits at the robots' rest points",
                    self.mixed.assignment_bound(found.leaders, pure)))
        return tuple(rows)

    def _pure_bounds(self) -> tuple[float, float]:
        """Each pure order's proven bound (inf: impossible; 0: no claim)."""
        return pure_bounds(self.orders)

    def _class_bound(self, cand: PlanCandidate) -> float:
        if cand is self.best:
            return self.optimum_bound
        for leader, order in enumerate(self.orders):
            if cand.method == f"delay (robot {leader + 1} first)":
                if isinstance(order, LeastDelay):
                    return order.lower_bound
                if isinstance(order, DelayError) and not order.certified:
                    return math.inf
        return math.nan

    @property
    def passing_orders(self) -> tuple[int, ...]:
        """Per collision component (largest first), the robot the best motion lets pass first.

        Read at each component's deepest point (a, b): the curve passes below it (robot 1
        is there first) when its s2 at s1 = a is below b.
        """
        sigma = np.linspace(0.0, 1.0, 20001)
        s1, s2 = (np.asarray(v, dtype=float) for v in self.best.curve(sigma))
        out = []
        for comp in self.coordination_map.components:
            point = comp.deepest
            a = point.s1 if point is not None else float(np.mean(comp.s1_range))
            b = point.s2 if point is not None else float(np.mean(comp.s2_range))
            below = float(np.max(s2[s1 <= a], initial=0.0)) < b
            out.append(0 if below else 1)
        return tuple(out)

    def order_lines(self) -> list[str]:
        """Three lines: the winning order, its lower bound (and what proves it), the gap."""
        orders = self.passing_orders
        if not orders:
            order = "no collision component: nothing to pass"
        else:
            order = ", ".join(f"robot {r + 1} first at C{k + 1}" for k, r in enumerate(orders))
            kind = "pure" if len(set(orders)) == 1 else "mixed"
            order = f"{kind} order: {order} ({self.best.note or self.best.method})"
        bound = self.optimum_bound
        if bound > self.lower_bound:
            why = ("the exact least delay of each pure order, one component"
                   if self.mixed is None else
                   f"the relaxation over the order assignments of {self.mixed.clusters} "
                   "clusters of proven collisions")
        else:
            why = "T_lb = max(T1*, T2*)"
        return [f"winning {order}",
                f"lower bound of every coordination: {bound:.6f} s ({why})",
                f"gap: makespan {self.best.makespan:.6f} s is "
                f"{(self.best.makespan / bound - 1) * 100:.4f}% above the lower bound"]

    def table(self) -> str:
        """A plain-text comparison table."""
        lines = [f"{'method':<28}{'makespan s':>12}{'gap to T_lb':>13}{'clearance mm':>14}"
                 f"{'time s':>9}"]
        for row in self.rows:
            ok = math.isfinite(row.makespan_s)
            took = f"{row.planning_time_s:>9.3f}" if math.isfinite(row.planning_time_s) else (
                f"{'—':>9}")
            lines.append(
                f"{row.method:<28}"
                + (f"{row.makespan_s:>12.4f}{row.gap_to_lower_bound * 100:>12.2f}%"
                   f"{row.min_clearance_m * 1000:>14.2f}" if ok else f"{'—':>12}{'—':>13}"
                   f"{'—':>14}")
                + took + (f"  ({row.note})" if row.note else ""))
        t1, t2 = self.solo_durations
        lines.append(f"lower bound T_lb = max(T1*, T2*) = {self.lower_bound:.4f} s "
                     f"(T1* = {t1:.4f} s, T2* = {t2:.4f} s)")
        for leader, order in enumerate(self.orders):
            if isinstance(order, LeastDelay):
                lines.append(order.describe())
            elif isinstance(order, DelayError):
                lines.append(f"robot {leader + 1} first: {order}")
        return "\n".join(lines)


def pure_bounds(orders) -> tuple[float, float]:
    """Each pure order's proven bound [s] (inf: shown impossible; 0: no claim)."""
    out = []
    for order in orders:
        if isinstance(order, LeastDelay):
            out.append(order.lower_bound)
        elif isinstance(order, DelayError) and not order.certified:
            out.append(math.inf)
        else:
            out.append(0.0)
    return out[0], out[1]


def optimum_bound(lower_bound: float, orders, mixed: MixedOrders | None,
                  components: int) -> float:
    """The best proven lower bound [s] (:attr:`PlanResult.optimum_bound`).

    Args:
        lower_bound: T_lb = max(T1*, T2*) [s].
        orders: Per pure order its :class:`LeastDelay` or :class:`DelayError` (or None).
        mixed: The mixed-order analysis (None with fewer than two components).
        components: Number of collision components of the map.
    """
    pure = pure_bounds(orders)
    if mixed is not None:
        bound = mixed.lower_bound(pure)
        return lower_bound if math.isnan(bound) else max(lower_bound, bound)
    if components != 1 or 0.0 in pure:
        return lower_bound
    return max(lower_bound, min(pure))
