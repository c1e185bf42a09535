r"""Mixed passing orders: waits at rest points, and a lower bound per order assignment.

With several collision components each is passed in its own order, and the motion may be
mixed (robot 1 first at one component, robot 2 first at another). Fix an **assignment** (a
leader per component). Write t*_r(s) for robot r's solo arrival time at s and
W_r(s) = t_r(s) − t*_r(s) for how much later a motion is there; W_r is nondecreasing for
every feasible motion (pointwise maximality, ``docs/optimality.md``). A point (a, b) of a
component that robot 1 passes first must be left by robot 1 before robot 2 arrives:

.. math::

    t^*_2(b) + W_2(b^-) \;\ge\; t^*_1(a) + W_1(a^+),

linear in W, with only differences of two unknowns: a longest-path problem (the LP of
difference constraints), solved exactly by Bellman–Ford; a positive cycle proves the
assignment infeasible.

- **Lower bound** (a relaxation): W may grow anywhere (a robot pausing at any s, at full
  speed on either side), the constraints only at the grid points the map proves colliding
  (sampled distance ≤ the margin). Every motion of the assignment satisfies them, so
  max_r (T*_r + W_r(1⁻)) bounds its makespan from below. The proven points are grouped in
  clusters connected for certain (neighbours joined where the Lipschitz bound keeps the
  whole segment between them in collision), so that every motion passes a cluster on one
  side and a motion passing between two clusters is covered by some assignment: the least
  bound over all assignments bounds every motion.
- **Waits at rest points** (a motion): W may grow only at the robot's rest points (its
  start and the corners of its path, where the solo motion stops anyway), the constraints
  at every cell not certified free (each cell's worst corner, so the whole cell is kept
  clear): the least waits give a motion through certified-free cells, which is then
  narrowed towards the waits of the proven points (bisection on the certified clearance
  of the actual motion), each wait then lowered on its own as far as the certificate along
  the motion allows.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from coordspace.cspace import FREE, CurveClearance, clearance_along, decided_clearance
from coordspace.curves.schedule import WaitCurve
from coordspace.planning.delay import (
    CERTIFICATE_TOLERANCE,
    CERTIFIED_BUFFER,
    DELAY_TOLERANCE,
    Bracket,
)
from coordspace.planning.precedence import ChainGraph, precedence_edges
from coordspace.planning.profiles import ArrivalProfiles, cell_points
from coordspace.planning.relaxation import relaxation_bounds
from coordspace.planning.solo import SoloMotion

__all__ = ["MAX_COMPONENTS", "MAX_MOTIONS", "MixedOrders", "OrderAssignment", "mixed_orders"]

#: More components than this: assignments are not enumerated (2^C of them); the bound keeps
#: the largest clusters of proven collisions.
MAX_COMPONENTS = 8
#: Assignments whose motion is built and certified: those whose cells' waits are the fastest
#: (the narrowing moves each towards the proven points' waits by less than a cell).
MAX_MOTIONS = 4
#: Bisection steps between the proven points' waits and the cells' waits.
NARROWING_STEPS = 12


@dataclass(frozen=True)
class OrderAssignment:
    """One assignment of a leader to every collision component, and what it allows.

    Attributes:
        leaders: Per component (largest first, as the map lists them), the robot that
            passes it first (0 or 1).
        makespan: The best waits-at-rest-points motion's makespan [s]; inf where the
            cells admit none.
        waits: Per robot, its waits [s] at the start and at each rest point; None where
            there is no motion.
        curve: The motion; None where there is none.
        clearance: Its certified clearance; None where there is no motion.
    """

    leaders: tuple[int, ...]
    makespan: float
    waits: tuple[tuple[float, ...], tuple[float, ...]] | None = None
    curve: WaitCurve | None = None
    clearance: CurveClearance | None = None

    def describe(self) -> str:
        """One line: the order at each component and the makespan."""
        orders = ", ".join(f"C{k + 1}: robot {r + 1} first" for k, r in enumerate(self.leaders))
        return f"{orders}: waits at rest points {self.makespan:.6f} s"


@dataclass(frozen=True)
class MixedOrders:
    """The mixed-order analysis of one scene.

    Attributes:
        assignments: The assignments of the map's components whose waits motion was built
            and certified (the :data:`MAX_MOTIONS` fastest of those the cells admit).
        bounds: The relaxation bound [s] of every assignment of the proven clusters
            (leaders per cluster ↦ bound) not shown infeasible.
        clusters: Number of clusters of proven collision points (at most
            :data:`~coordspace.planning.relaxation.MAX_CLUSTERS`: the largest are kept).
        owners: The map component (index in the map's ``components``) of each cluster.
    """

    assignments: tuple[OrderAssignment, ...]
    bounds: dict
    clusters: int
    owners: tuple[int, ...] = ()

    def assignment_bound(self, leaders: tuple[int, ...],
                         pure: tuple[float, float] = (0.0, 0.0)) -> float:
        """Lower bound [s] of the motions passing each map component as ``leaders`` say.

        Those motions pass every cluster of a component in its order: the relaxation bound
        of that cluster assignment (inf where it is shown infeasible; nan where the
        clusters were not enumerated), tightened by ``pure`` for a pure one.
        """
        if self.clusters > MAX_COMPONENTS or any(k < 0 for k in self.owners):
            return float("nan")
        implied = tuple(leaders[k] for k in self.owners)
        bound = self.bounds.get(implied, np.inf)
        if len(set(leaders)) == 1:
            bound = max(bound, pure[leaders[0]])
        return float(bound)

    def lower_bound(self, pure: tuple[float, float] = (0.0, 0.0)) -> float:
        """A lower bound of every coordination's makespan [s] (nan: none).

        The least bound over the assignments; the two pure ones (every cluster passed first
        by the same robot) take ``pure[r]`` instead where it is tighter (the exact least
        delay's bound, inf for an order shown impossible; 0, the default, claims nothing).
        """
        if self.clusters > MAX_COMPONENTS:
            return float("nan")
        values = []
        for leaders, bound in self.bounds.items():
            if self.clusters and len(set(leaders)) == 1:
                bound = max(bound, pure[leaders[0]])
            values.append(bound)
        return float(min(values, default=np.inf))

    @property
    def best(self) -> OrderAssignment | None:
        """The assignment with the fastest waits motion, None if there is none."""
        found = [a for a in self.assignments if a.curve is not None]
        return min(found, key=lambda a: a.makespan) if found else None


def _rest_waits(points_by_component, leaders, profiles: ArrivalProfiles):
    """Least waits at rest points keeping every component's points in the leaders' order."""
    sizes = (len(profiles.rest_s[0]) + 1, len(profiles.rest_s[1]) + 1)
    graph = ChainGraph(sizes)

    def index_of(robot, s, leaving):
        return graph.node(robot, profiles.rest_index(robot, s, leaving))

    systems = []
    for pts, lead in zip(points_by_component, leaders, strict=True):
        system = precedence_edges(pts, lead, profiles, index_of)
        if system is None:
            return None
        systems.append(system)
    x = graph.solve(systems)
    if x is None:
        return None
    out = []
    for r in (0, 1):
        cumulative = x[graph.start[r]:graph.start[r] + sizes[r]]
        out.append(np.diff(np.concatenate(([0.0], cumulative))))
    return tuple(np.maximum(w, 0.0) for w in out)


def _proven_points(cmap) -> list[np.ndarray]:
    """Per map component: the grid points of its cells that the map proves colliding."""
    dmap, cert = cmap.distance_map, cmap.certificate
    labels, _ = ndimage.label(cert.status != FREE, structure=np.ones((3, 3), dtype=int))
    proven = dmap.distance <= dmap.safety_margin
    out = []
    for comp in cmap.components:
        cells = labels == comp.label
        corners = np.zeros(proven.shape, dtype=bool)
        for a in (0, 1):
            for b in (0, 1):
                corners[a:a + cells.shape[0], b:b + cells.shape[1]] |= cells
        i, j = np.nonzero(corners & proven)
        out.append(np.column_stack((dmap.s1[i], dmap.s2[j])))
    return out


def _curve(profiles: ArrivalProfiles, waits, leaders) -> WaitCurve:
    """The motion of these waits at the rest points."""
    orders = "/".join(str(r + 1) for r in leaders)
    return WaitCurve(profiles.solos, tuple(profiles.rest_t), tuple(map(tuple, waits)),
                     f"waits at rest points (orders {orders})")


def _motion(space, profiles: ArrivalProfiles, waits, leaders,
            threshold: float | None = None) -> tuple[WaitCurve, CurveClearance]:
    """The waits' motion and its certificate, decided against ``threshold`` [m].

    The threshold is the margin and the buffer by default; decided to 1e-10 m.
    """
    curve = _curve(profiles, waits, leaders)
    if threshold is None:
        threshold = space.safety_margin + CERTIFIED_BUFFER
    return curve, clearance_along(space, curve, tolerance=CERTIFICATE_TOLERANCE,
                                  margin=threshold)


def _narrowed(space, profiles: ArrivalProfiles, cell_waits, proven_waits, leaders):
    """Waits between the proven points' and the cells', certified clear, and their motion.

    The closest to the proven points' waits that is certified clear by the buffer (the
    cells' own waits if none is; those certified at the margin itself as a last resort).
    """
    threshold = space.safety_margin + CERTIFIED_BUFFER
    curve, cl = _motion(space, profiles, cell_waits, leaders)
    if not cl.lower_bound > threshold:
        plain = decided_clearance(space, curve)
        return (curve, plain, cell_waits) if plain.is_clear(space.safety_margin) else None
    best = (curve, cl, cell_waits)
    if proven_waits is None:
        return best
    lo, hi = 0.0, 1.0
    for _ in range(NARROWING_STEPS):
        mid = 0.5 * (lo + hi)
        waits = tuple(p + mid * (c - p) for p, c in zip(proven_waits, cell_waits, strict=True))
        curve, cl = _motion(space, profiles, waits, leaders)
        if cl.lower_bound > threshold:
            hi, best = mid, (curve, cl, waits)
        else:
            lo = mid
    return best


class _WaitSearch:
    """One wait of a schedule as the parameter of a :class:`~.delay.Bracket` search."""

    def __init__(self, space, profiles: ArrivalProfiles, waits, robot: int, index: int, leaders):
        self.space, self.profiles, self.leaders = space, profiles, leaders
        self.waits, self.robot, self.index = waits, robot, index
        self.margin = space.safety_margin

    def schedule(self, value: float):
        """The waits with this one set to ``value`` [s]."""
        out = [np.array(w, dtype=float) for w in self.waits]
        out[self.robot][self.index] = value
        return tuple(out)

    def decide(self, value: float, buffer: float = 0.0):
        """``"clear"``, ``"collides"`` or ``"undecided"`` against margin + buffer."""
        threshold = self.margin + buffer
        _, cl = _motion(self.space, self.profiles, self.schedule(value), self.leaders,
                        threshold)
        if cl.lower_bound > threshold:
            return "clear", cl
        return ("collides" if cl.sampled_minimum <= threshold else "undecided"), cl


def _tightened(space, profiles: ArrivalProfiles, motion, proven_waits, leaders):
    """Each wait lowered towards the proven points' as far as the certificate allows.

    One wait at a time (the larger differences first), by false position on the certified
    clearance of the actual motion, to 1e-6 s or half a buffer of clearance: the map's cell
    slack left in the narrowed schedule goes, as for the least delay.
    """
    _, cl, waits = motion
    if proven_waits is None:
        return motion
    waits = tuple(np.array(w, dtype=float) for w in waits)
    order = sorted(((float(w[j] - p[j]), r, j) for r, (w, p) in
                    enumerate(zip(waits, proven_waits, strict=True)) for j in range(len(w))),
                   reverse=True)
    for gap, r, j in order:
        if gap <= DELAY_TOLERANCE:
            break
        search = _WaitSearch(space, profiles, waits, r, j, leaders)
        low = float(proven_waits[r][j])
        verdict, low_cl = search.decide(low, CERTIFIED_BUFFER)
        if verdict == "clear":
            waits, cl = search.schedule(low), low_cl
            continue
        threshold = space.safety_margin + CERTIFIED_BUFFER
        bracket = Bracket(low, low_cl.sampled_minimum - threshold, float(waits[r][j]),
                          cl.sampled_minimum - threshold, low, cl)
        bracket.narrow(search, CERTIFIED_BUFFER, DELAY_TOLERANCE,
                       accept=0.5 * CERTIFIED_BUFFER)
        waits, cl = search.schedule(bracket.hi), bracket.hi_clearance
    return _curve(profiles, waits, leaders), cl, waits


def mixed_orders(space, cmap, solos: tuple[SoloMotion, SoloMotion]) -> MixedOrders:
    """The fastest assignments' waits-at-rest-points motions, and every relaxation bound.

    Every assignment of the map's components is solved for its cells' waits; the
    :data:`MAX_MOTIONS` fastest are narrowed and certified. Every assignment of the proven
    clusters gets its relaxation bound.

    Args:
        space: The coordination space.
        cmap: Its map (components of the cells not certified free, proven points).
        solos: Both robots' solo time-optimal motions.
    """
    profiles = ArrivalProfiles(solos)
    bounds, clusters, owners = relaxation_bounds(cmap, profiles)
    count = len(cmap.components)
    if count > MAX_COMPONENTS:
        return MixedOrders((), bounds, clusters, owners)
    cells, proven = cell_points(cmap), _proven_points(cmap)
    feasible = []  # (makespan of the cells' waits, leaders, the waits)
    for leaders in itertools.product((0, 1), repeat=count):
        points = [first if lead == 0 else second
                  for (first, second), lead in zip(cells, leaders, strict=True)]
        cell_waits = _rest_waits(points, leaders, profiles)
        if cell_waits is not None:
            span = max(so.duration + float(np.sum(w)) for so, w in zip(solos, cell_waits,
                                                                        strict=True))
            feasible.append((span, leaders, cell_waits))
    feasible.sort(key=lambda item: item[0])
    found = []
    for _, leaders, cell_waits in feasible[:MAX_MOTIONS]:
        proven_waits = _rest_waits(proven, leaders, profiles)
        motion = _narrowed(space, profiles, cell_waits, proven_waits, leaders)
        if motion is None:
            continue
        motion = _tightened(space, profiles, motion, proven_waits, leaders)
        curve, cl, waits = motion
        found.append(OrderAssignment(leaders, curve.makespan,
                                     tuple(tuple(float(w) for w in ws) for ws in waits),
                                     curve, cl))
    return MixedOrders(tuple(found), bounds, clusters, owners)
