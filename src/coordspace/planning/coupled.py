r"""The coupled optimisation: each robot may yield anywhere, slowing down or stopping mid-path.

Waits at rest points (:mod:`.mixed`) let a robot give way only where it stops anyway. Where
a robot must yield inside a piece of its path (to pass first at one component and second at
a later one, with no corner between), the motion needs both robots' dynamics at once. This
module searches both robots' phase planes, each answering the other (``docs/optimality.md``,
section 5):

- **The lattice.** Time runs in equal steps dt = T_lb / :data:`STEPS`. Robot r's path is
  cut at its rest points (start, corners, goal); each segment gets a uniform grid of
  positions with spacing δs and speed levels v = k·δv with δv = 2 δs / dt, so that a step
  at constant acceleration (k′ − k) δv / dt lands on the grid: m′ = m + k + k′ (an even
  number of intervals per segment: a step keeps m + k's parity, and a segment ends at rest).
  The acceleration quantum is the robot's largest solo acceleration over
  :data:`ACCELERATION_LEVELS`. A step stays in its segment, arrives at the segment's end at
  rest (the robot stops at its corners), and meets the robot's torque, acceleration and
  speed limits at both its ends (the rows of :func:`~coordspace.timing.linear_constraints`
  along the robot's own path; the two sides of each corner).
- **Best responses.** With the other robot's positions fixed per layer, an order
  assignment of the map's components is a band of cells that moves with time: the robot
  may not reach a component's cells in the rows the other (the leader there) has not left
  at a step's start, and must have left them in every row the other (the follower) reaches
  by its end. The robot's earliest motion in the band is a breadth-first search in time
  over its lattice (:func:`~.coupled_search.band_search`; each robot's least steps to its
  goal, from a backward search, prune what cannot finish in time): exact on the lattice.
  Starts: the cells' relaxation of the :data:`SEEDS` fastest feasible assignments
  (:func:`~.profiles.pause_positions`: each robot at its solo speed, pausing where the order
  constraints ask, with :data:`SEED_BUFFER` steps to spare, slowed down as much as the
  lattice is slower than the robots); one robot responds, then each to the other,
  :data:`ROUNDS` times. Every response and what it responded to form a pair clear of the
  cells not certified free.
- **The motion.** The fastest pair, each robot at constant acceleration over each step
  (:class:`~coordspace.curves.StepCurve`), is a coordination curve: the planner certifies it
  and time-scales it optimally along itself, which removes most of the lattice's slowness
  (and any excess of a limit between its lattice points).

It runs where the best certified motion lies above the lower bound of every coordination
by more than :data:`TRIGGER_GAP` (the relaxation lets a robot pause anywhere: yielding
inside a piece is what it may cost). Memory is bounded before work: :data:`MAX_STATES` per
robot's lattice, :data:`MAX_ENTRIES` per search (a search over it gives no motion).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from coordspace.cspace import FREE
from coordspace.curves.solo import SoloCurve
from coordspace.curves.steps import StepCurve
from coordspace.planning.coupled_search import band_search, robot_successors, steps_to_goal
from coordspace.planning.profiles import ArrivalProfiles, pause_positions
from coordspace.timing import CoupledSystem, linear_constraints

__all__ = ["ACCELERATION_LEVELS", "MAX_ENTRIES", "MAX_STATES", "ROUNDS", "SEEDS",
           "SEED_BUFFER", "STEPS", "TRIGGER_GAP", "CoupledMotion", "coupled_motion"]

#: Time steps over the lower bound T_lb.
STEPS = 60
#: Acceleration levels up to each robot's largest solo acceleration.
ACCELERATION_LEVELS = 6
#: Lattice states of one robot at most (about a dozen steps of 8 bytes are stored for each).
MAX_STATES = 2_000_000
#: Layer entries of one search at most (8 bytes each).
MAX_ENTRIES = 12_000_000
#: Rounds of best responses from each start.
ROUNDS = 3
#: Assignments whose cells' relaxation starts the best responses.
SEEDS = 3
#: Time steps each order constraint of a start holds to spare.
SEED_BUFFER = 2
#: More map components than this: no assignment starts.
MAX_COMPONENTS = 8
#: Run where the best motion is more than this above the lower bound (relative).
TRIGGER_GAP = 0.005


@dataclass(frozen=True)
class CoupledMotion:
    """The result of the coupled search.

    Attributes:
        curve: The fastest pair of lattice motions as a curve; None where none was found.
        makespan: Its makespan [s] (inf where none).
        dt: The time step [s].
        entries: Layer entries the searches stored, all together.
        note: Why there is no motion ("" where there is one).
    """

    curve: StepCurve | None
    makespan: float
    dt: float
    entries: int
    note: str = ""


@dataclass(frozen=True)
class _Lattice:
    """One robot's lattice: positions, speed units and its admissible steps."""

    s: np.ndarray  # (M + 1,) positions
    dv: np.ndarray  # (M + 1,) speed unit of the segment leaving each point
    levels: int  # K
    ptr: np.ndarray
    succ: np.ndarray
    togo: np.ndarray

    @property
    def goal(self) -> int:
        return (len(self.s) - 1) * (self.levels + 1)

    def motion(self, ids: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Positions and speeds of a sequence of state ids."""
        m, k = ids // (self.levels + 1), ids % (self.levels + 1)
        return self.s[m], k * self.dv[m]  # k > 0 only inside a segment


def _positions(solo, dt: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, int]:
    """Lattice positions, the speed unit leaving each, the end of its segment, and K.

    Uniform between rest points, with spacing at most a·dt²/2 for the acceleration quantum
    a = (largest solo |s̈|) / :data:`ACCELERATION_LEVELS`, and an even number of intervals
    per segment.
    """
    tr = solo.trajectory
    stops = np.asarray(tr.system.stops, dtype=float)
    bounds = np.unique(np.concatenate(([0.0], stops, [1.0])))
    t = np.linspace(0.0, tr.duration, 4001)
    sigma, speed, accel, _ = tr.solution.state_at(t)
    quantum = float(np.max(np.abs(accel))) / ACCELERATION_LEVELS
    spacing = quantum * dt * dt / 2
    s_parts, dv_parts, end_parts = [], [], []
    offset, levels = 0, 1
    for g in range(len(bounds) - 1):
        lo, hi = bounds[g], bounds[g + 1]
        # even: a step keeps m + k's parity, and the segment's end is reached at rest (k = 0)
        n = 2 * max(1, math.ceil((hi - lo) / spacing / 2))
        ds = (hi - lo) / n
        unit = 2 * ds / dt
        inside = (sigma >= lo) & (sigma <= hi)
        levels = max(levels, math.ceil(float(np.max(speed[inside], initial=0.0)) / unit) + 1)
        s_parts.append(lo + ds * np.arange(n))
        dv_parts.append(np.full(n, unit))
        end_parts.append(np.full(n, offset + n))
        offset += n
    s = np.concatenate([*s_parts, [1.0]])
    dv = np.concatenate([*dv_parts, [0.0]])
    seg_end = np.concatenate([*end_parts, [offset]]).astype(np.int64)
    return s, dv, seg_end, levels


def _lattice(scenario, solo, dt: float) -> _Lattice | str:
    """Robot ``solo.robot``'s lattice and steps, or why there is none."""
    s, dv, seg_end, levels = _positions(solo, dt)
    if len(s) * (levels + 1) > MAX_STATES:
        return f"robot {solo.robot + 1}'s lattice would hold {len(s) * (levels + 1)} states"
    system = CoupledSystem(scenario, SoloCurve(solo.robot))
    rows = []
    for side in ("right", "left"):
        lc = linear_constraints(system.evaluate(s, side=side), system.limits)
        if lc.nonlinear:
            return f"its limits are not linear in (σ̈, σ̇²): {lc.nonlinear}"
        rows.append(lc)
    right, left = rows
    lo, hi = right.lower[0].astype(float), right.upper[0].astype(float)
    x_max = np.minimum(right.x_max, left.x_max)
    rest = np.zeros(len(s), dtype=bool)
    rest[np.unique(np.concatenate(([0], seg_end)))] = True
    ptr, succ = robot_successors((right.A, right.B, right.C), (left.A, left.B, left.C),
                                 lo, hi, x_max, dv, seg_end, rest, levels, dt)
    goal = (len(s) - 1) * (levels + 1)
    return _Lattice(s, dv, levels, ptr, succ, steps_to_goal(ptr, succ, goal))


class _Cells:
    """The map's components of cells not certified free, row by row, for the bands."""

    def __init__(self, cmap):
        blocked = cmap.certificate.status != FREE
        labels, _ = ndimage.label(blocked, structure=np.ones((3, 3), dtype=int))
        self.grids = (cmap.distance_map.s1, cmap.distance_map.s2)
        self.shape = blocked.shape
        big = max(self.shape) + 1
        # per component, robot and row of the other's axis: the lowest and highest cell
        self.low, self.high = [], []
        for comp in cmap.components:
            mask = labels == comp.label
            rows = []
            for robot in (0, 1):
                m = mask if robot == 0 else mask.T
                idx = np.arange(m.shape[0])[:, None]
                rows.append((np.where(m, idx, big).min(axis=0),
                             np.where(m, idx, -1).max(axis=0)))
            self.low.append([r[0] for r in rows])
            self.high.append([r[1] for r in rows])

    def of(self, robot: int, s: np.ndarray) -> np.ndarray:
        """Cell index along ``robot``'s axis (a position on a boundary: the cell above)."""
        n = self.shape[robot]
        return np.clip(np.searchsorted(self.grids[robot], s, side="right") - 1, 0, n - 1)

    def band(self, robot: int, other: np.ndarray, leaders: tuple[int, ...]):
        """Per layer, the cells a step of ``robot`` must start above and end below.

        ``other``: the other robot's positions per layer. A component the other passes
        first: the robot may not reach its cells in the rows the other has not left at the
        step's start. A component the robot passes first: it must have left its cells in
        every row the other reaches by the step's end.
        """
        now = self.of(1 - robot, other)
        before = np.concatenate(([now[0]], now[:-1]))
        n_rows = self.shape[1 - robot]
        lo = np.full(len(other), -1, dtype=np.int64)
        hi = np.full(len(other), self.shape[robot] + 1, dtype=np.int64)
        for k, lead in enumerate(leaders):
            if lead == robot:  # the highest cell of the rows up to the other's position
                reach = np.maximum.accumulate(self.high[k][robot])
                lo = np.maximum(lo, reach[now])
            else:  # the lowest cell of the rows from the other's position on
                left = np.minimum.accumulate(self.low[k][robot][::-1])[::-1]
                hi = np.minimum(hi, left[np.clip(before, 0, n_rows - 1)])
        return lo, hi


def _respond(lat: _Lattice, robot: int, cells: _Cells, other: np.ndarray,
             leaders: tuple[int, ...], max_steps: int) -> tuple[np.ndarray | None, int]:
    """The robot's earliest lattice motion in the assignment's band around ``other``."""
    cell = cells.of(robot, lat.s)
    lo, hi = cells.band(robot, other, leaders)
    found, codes, parent = band_search(lat.ptr, lat.succ, lat.togo, lat.levels + 1, cell,
                                       lo, hi, lat.goal, max_steps, MAX_ENTRIES)
    if found < 0:
        return None, len(codes)
    ids = []
    while found >= 0:
        ids.append(codes[found])
        found = parent[found]
    return np.array(ids[::-1]), len(codes)


def _padded(x: np.ndarray, n: int, value: float) -> np.ndarray:
    return np.concatenate((x, np.full(n - len(x), value)))


def _seeds(cmap, solos, dt: float, layers: int) -> list:
    """Both robots' positions per layer on the cells' relaxation of the fastest assignments.

    Every assignment of the map's components (at most 2^:data:`MAX_COMPONENTS`) whose
    cells admit one; the :data:`SEEDS` fastest.
    """
    if len(cmap.components) > MAX_COMPONENTS:
        return []
    profiles = ArrivalProfiles(solos)
    times = np.arange(layers) * dt
    found = []
    for leaders in itertools.product((0, 1), repeat=len(cmap.components)):
        pos = pause_positions(cmap, profiles, leaders, times, SEED_BUFFER * dt)
        if pos is not None:
            done = np.flatnonzero((pos[0] >= 1.0) & (pos[1] >= 1.0))
            found.append((done[0] if len(done) else layers, leaders, pos))
    found.sort(key=lambda item: item[0])
    return [(leaders, pos) for _, leaders, pos in found[:SEEDS]]


def coupled_motion(scenario, cmap, solos, upper: float) -> CoupledMotion:
    """The fastest pair of lattice motions found by best responses through certified cells.

    Starts: both robots on the cells' relaxation of the :data:`SEEDS` fastest assignments
    (:func:`~.profiles.pause_positions`). From a start
    one robot responds to the other's positions (its earliest lattice motion whose every
    step's rectangle of positions avoids the cells not certified free), then each responds
    to the other's response in turn, :data:`ROUNDS` times; every pair of a response and what
    it responded to is collision-free on the cells; the fastest is returned.

    Args:
        scenario: The scenario.
        cmap: Its certified map.
        solos: Both robots' solo optima (rest points, speeds and accelerations).
        upper: Makespan [s] of the best motion known (no slower response is searched);
            inf where there is none.
    """
    t_lb = max(solo.optimum for solo in solos)
    dt = t_lb / STEPS
    lattices = [_lattice(scenario, solo, dt) for solo in solos]
    for lat in lattices:
        if isinstance(lat, str):
            return CoupledMotion(None, math.inf, dt, 0, lat)
    cells = _Cells(cmap)
    limit = math.floor(upper / dt) if math.isfinite(upper) else 4 * STEPS
    # the lattice is slower than the robots (its accelerations are quantised): the starts
    # are slowed down as much, so that a response can keep up with them
    slow = max(lat.togo[0] * dt / solo.optimum for lat, solo in zip(lattices, solos,
                                                                      strict=True))
    starts = []
    for leaders, seed in _seeds(cmap, solos, dt / slow, limit + 2):
        starts += [(leaders, 0, seed[0]), (leaders, 1, seed[1])]
    best, entries = None, 0
    for leaders, first, fixed in starts:
        motions = [None, None]
        mover = 1 - first
        for _ in range(2 * ROUNDS):
            ids, used = _respond(lattices[mover], mover, cells, fixed, leaders, limit)
            entries += used
            if ids is None:
                break
            motions[mover] = lattices[mover].motion(ids)
            if motions[1 - mover] is not None:
                n = max(len(motions[0][0]), len(motions[1][0]))
                if best is None or n - 1 < best[0]:
                    best = (n - 1, motions[0], motions[1])
                    limit = n - 1
            fixed = _padded(motions[mover][0], limit + 2, 1.0)
            mover = 1 - mover
    if best is None:
        return CoupledMotion(None, math.inf, dt, entries,
                             "no pair of lattice motions is faster than the best motion known")
    n, (s1, v1), (s2, v2) = best
    s = np.vstack((_padded(s1, n + 1, 1.0), _padded(s2, n + 1, 1.0)))
    v = np.vstack((_padded(v1, n + 1, 0.0), _padded(v2, n + 1, 0.0)))
    # a step in which both stand still is time the curve does not move: both wait less
    still = np.all((s[:, 1:] == s[:, :-1]) & (v[:, 1:] == 0) & (v[:, :-1] == 0), axis=0)
    keep = np.concatenate(([True], ~still))
    s, v, n = s[:, keep], v[:, keep], int(np.count_nonzero(keep)) - 1
    curve = StepCurve(dt, s, v, f"coupled search ({n} steps of {dt * 1000:.3g} ms)")
    return CoupledMotion(curve, curve.makespan, dt, entries)
