"""A brute-force, resolution-optimal oracle for the two-robot minimum-makespan problem.

Independent of :mod:`coordspace.timing` and :mod:`coordspace.planning`: it reads only the
robot model (mass matrix, Coriolis and gravity torques, limits), the paths and the sampled
distance between the robots.

Lattice. Time is split into steps of ``dt``. Each robot's path is cut at its corners (where
the tangent direction jumps) into segments; segment i has a uniform position lattice of
spacing δs_i (so corners are lattice points) and velocities ṡ = k δv_i, δv_i = 2 δs_i / dt.
A step of constant path acceleration a = (k' − k) δv_i / dt from (m, k) lands exactly on
m' = m + k + k', and its midpoint in time on the quarter lattice 4m + 3k + k' (spacing
δs_i / 4). A step may not pass a corner; it may arrive at a corner or the goal only at rest
(k' = 0). At rest at its start, a corner or its goal a robot may wait (a = 0). A step is
admissible where the torque, joint velocity (and joint acceleration) limits and the tool
speed limit hold at both its ends (start state and end state, each with the step's a).

Search. Breadth-first over time layers of joint states (m1, k1, m2, k2), each visited once
(the earliest layer: dynamics and collision do not depend on time, so this is exact); the
successors of a joint state are the products of each robot's admissible steps, kept where
both robots are clear of each other (distance > safety margin) at the end point and at the
step's midpoint. Pruning by each robot's own least number of steps to its goal h_r (a
backward search on its own lattice) against a given upper bound keeps the search exact on
the lattice. The result is the least makespan on the lattice (a multiple of dt).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba as nb
import numpy as np

from coordspace.cspace import CoordinationSpace

__all__ = ["OracleResult", "RobotLattice", "oracle", "robot_lattice"]

#: Relative nudge into a segment when its coefficients are evaluated at its ends.
_INWARD = 1e-9
#: Tangent turn [rad] above which a junction of path pieces is a corner.
_CORNER_TURN = 1e-7
_UNREACHED = np.iinfo(np.int32).max


@dataclass(frozen=True)
class RobotLattice:
    """One robot's lattice, its admissible steps and its least steps to the goal.

    Attributes:
        s: Path position of each lattice position p [normalised], shape (P+1,).
        s_quarter: Path position of each quarter-lattice index, shape (4P+1,).
        pos: Lattice position of each kept state, shape (S,).
        speed: ṡ of each kept state [1/s], shape (S,).
        start: Index of the start state (at rest at s = 0).
        goal: Index of the goal state (at rest at s = 1).
        succ_ptr: CSR row pointers of the admissible steps, shape (S+1,).
        succ: Target state of each step, shape (E,).
        succ_mid: Quarter-lattice index of each step's midpoint, shape (E,).
        h: Least number of steps from each state to the goal, shape (S,).
        corners: The path's corners [normalised s].
    """

    s: np.ndarray
    s_quarter: np.ndarray
    pos: np.ndarray
    speed: np.ndarray
    start: int
    goal: int
    succ_ptr: np.ndarray
    succ: np.ndarray
    succ_mid: np.ndarray
    h: np.ndarray
    corners: np.ndarray

    @property
    def n_states(self) -> int:
        """Number of kept states (reachable from the start and reaching the goal)."""
        return len(self.pos)


@dataclass(frozen=True)
class OracleResult:
    """The oracle's lattice-optimal motion pair.

    Attributes:
        makespan: Least makespan on the lattice [s] (steps × dt).
        steps: Number of time steps.
        dt: Time step [s].
        t: Times of the lattice motion [s], shape (steps+1,).
        s: Path positions of both robots, shape (2, steps+1).
        speed: ṡ of both robots [1/s], shape (2, steps+1).
        visited: Number of joint states visited.
        lattices: The two robots' lattices.
    """

    makespan: float
    steps: int
    dt: float
    t: np.ndarray
    s: np.ndarray
    speed: np.ndarray
    visited: int
    lattices: tuple[RobotLattice, RobotLattice]


# ----------------------------------------------------------------------- geometry of a path
def path_corners(path) -> np.ndarray:
    """s at the junctions of ``path``'s pieces where the unit tangent turns."""
    pieces = path.pieces
    cum = np.cumsum([p.length for p in pieces])
    out = []
    for k in range(len(pieces) - 1):
        t0 = np.asarray(pieces[k].end_tangent, dtype=float)
        t1 = np.asarray(pieces[k + 1].start_tangent, dtype=float)
        turn = math.atan2(t0[0] * t1[1] - t0[1] * t1[0], t0[0] * t1[0] + t0[1] * t1[1])
        if abs(turn) > _CORNER_TURN:
            out.append(cum[k] / cum[-1])
    return np.array(out, dtype=float)


def _check_model(task) -> None:
    arm = task.arm
    if np.any(np.asarray(arm.viscous_friction) != 0) or np.any(
            np.asarray(arm.coulomb_friction) != 0):
        raise NotImplementedError(f"{arm.name}: the oracle does not model friction")
    if arm.no_load_speeds is not None:
        raise NotImplementedError(f"{arm.name}: the oracle does not model torque-speed lines")
    if arm.n_joints != 2:
        raise NotImplementedError(f"{arm.name}: the oracle handles 2-link arms only")


def _largest_speed(task, grid: int = 4001) -> float:
    """Largest ṡ [1/s] the joint velocity and tool speed limits allow anywhere on the path."""
    arm, jp = task.arm, task.joint_path
    best = math.inf
    if task.path_speed_limit is not None:
        best = task.path_speed_limit / task.path.length
    if arm.joint_velocity_limits is not None:
        dq = np.abs(jp.evaluate(np.linspace(0.0, 1.0, grid)).dq)
        vmax = np.array([min(-lo, hi) for lo, hi in arm.joint_velocity_limits])
        with np.errstate(divide="ignore"):
            best = min(best, float(np.max(np.min(vmax / dq, axis=1))))
    if not math.isfinite(best):
        raise ValueError(f"{arm.name}: no velocity limit bounds ṡ; give the lattice explicitly")
    return best


# ----------------------------------------------------------------------- one robot's lattice
def _tables(task, s: np.ndarray) -> np.ndarray:
    """Per position: θ' (2), θ'' (2), A = M θ' (2), B = M θ'' + C(θ, θ')θ' (2), G = g(θ) (2)."""
    arm = task.arm
    smp = task.joint_path.evaluate(s)
    mass = arm.mass_matrix(smp.q)
    a = np.einsum("nij,nj->ni", mass, smp.dq)
    b = np.einsum("nij,nj->ni", mass, smp.ddq) + arm.coriolis(smp.q, smp.dq)
    g = arm.gravity_torque(smp.q)
    return np.ascontiguousarray(np.concatenate((smp.dq, smp.ddq, a, b, g), axis=1))


def _bounds(arm) -> np.ndarray:
    """Torque, joint velocity and joint acceleration (lower, upper) per joint, (3, 2, 2)."""
    out = np.full((3, 2, 2), np.inf)
    out[:, :, 0] = -np.inf
    for row, lim in enumerate((arm.torque_limits, arm.joint_velocity_limits,
                               arm.joint_acceleration_limits)):
        if lim is not None:
            out[row] = np.asarray(lim, dtype=float)
    return out


@nb.njit(cache=True)
def _admissible(tab, p, sd, a, bounds, tool):  # pragma: no cover
    """Whether the limits hold at position row ``p`` of ``tab`` with ṡ = sd, s̈ = a."""
    if sd > tool:
        return False
    for j in range(2):
        v = tab[p, j] * sd
        if v < bounds[1, j, 0] or v > bounds[1, j, 1]:
            return False
        acc = tab[p, 2 + j] * sd * sd + tab[p, j] * a
        if acc < bounds[2, j, 0] or acc > bounds[2, j, 1]:
            return False
        tau = tab[p, 4 + j] * a + tab[p, 6 + j] * sd * sd + tab[p, 8 + j]
        if tau < bounds[0, j, 0] - 1e-12 or tau > bounds[0, j, 1] + 1e-12:
            return False
    return True


@nb.njit(cache=True)
def _steps(n_pos, kmax, seg_end, seg_dv, seg_kmax, tab_right, tab_left, bounds, tool, dt,
           waits):  # pragma: no cover
    """All admissible steps between dense states p (kmax+1) + k: (src, dst, mid quarter)."""
    cap = 1024
    src = np.empty(cap, np.int64)
    dst = np.empty(cap, np.int64)
    mid = np.empty(cap, np.int64)
    n = 0
    for p in range(n_pos):
        end = seg_end[p]
        dv = seg_dv[p]
        for k in range(seg_kmax[p] + 1):
            if end < 0:  # the goal: wait only
                ks = -1
            else:
                ks = seg_kmax[p]
            for k2 in range(-1, ks + 1):
                if k2 == -1:  # the wait at rest
                    if k != 0 or not waits[p]:
                        continue
                    p2, kk, a = p, 0, 0.0
                    if not _admissible(tab_left if end < 0 else tab_right, p, 0.0, 0.0,
                                       bounds, tool):
                        continue
                    q = 4 * p
                else:
                    if k + k2 == 0:
                        continue
                    p2 = p + k + k2
                    if p2 > end or (p2 == end and k2 != 0):
                        continue
                    kk = k2
                    a = (k2 - k) * dv / dt
                    if not _admissible(tab_right, p, k * dv, a, bounds, tool):
                        continue
                    if not _admissible(tab_left, p2, k2 * dv, a, bounds, tool):
                        continue
                    q = 4 * p + 3 * k + k2
                if n == cap:
                    cap *= 2
                    src = np.resize(src, cap)
                    dst = np.resize(dst, cap)
                    mid = np.resize(mid, cap)
                src[n] = p * (kmax + 1) + k
                dst[n] = p2 * (kmax + 1) + kk
                mid[n] = q
                n += 1
    return src[:n], dst[:n], mid[:n]


def _bfs(n_states: int, start: int, src: np.ndarray, dst: np.ndarray) -> np.ndarray:
    """Least number of edges from ``start`` to every state (``_UNREACHED`` if none)."""
    order = np.argsort(src, kind="stable")
    ptr = np.searchsorted(src[order], np.arange(n_states + 1))
    return _bfs_csr(n_states, start, ptr, dst[order])


@nb.njit(cache=True)
def _bfs_csr(n_states, start, ptr, dst):  # pragma: no cover
    dist = np.full(n_states, 2147483647, np.int32)
    queue = np.empty(n_states, np.int64)
    dist[start] = 0
    queue[0] = start
    head, tail = 0, 1
    while head < tail:
        u = queue[head]
        head += 1
        for e in range(ptr[u], ptr[u + 1]):
            v = dst[e]
            if dist[v] == 2147483647:
                dist[v] = dist[u] + 1
                queue[tail] = v
                tail += 1
    return dist


def robot_lattice(task, dt: float, levels: int) -> RobotLattice:
    """One robot's lattice for time step ``dt`` and about ``levels`` velocity levels.

    δv = ṡ_max / levels (ṡ_max the largest ṡ the velocity limits allow on the path), and
    segment i between consecutive corners gets the spacing closest to δv dt / 2 that divides
    it into an even number of intervals, δv_i = 2 δs_i / dt.

    Args:
        task: The robot's task (its arm, path and path speed limit).
        dt: Time step [s].
        levels: Target number of velocity levels.
    """
    _check_model(task)
    corners = path_corners(task.path)
    bounds_s = np.concatenate(([0.0], corners, [1.0]))
    dv_target = _largest_speed(task) / levels
    # m + k is invariant mod 2 under steps (m' + k' = m + k + 2k'), so a robot at rest at a
    # segment's start reaches its end at rest only if the segment has an even count
    counts = 2 * np.maximum(1, np.round(np.diff(bounds_s) / (dv_target * dt))).astype(int)
    offsets = np.concatenate(([0], np.cumsum(counts)))
    n_pos = int(offsets[-1]) + 1
    s = np.empty(n_pos)
    seg_right = np.empty(n_pos, int)
    for i, n_i in enumerate(counts):
        s[offsets[i]:offsets[i + 1]] = bounds_s[i] + np.arange(n_i) * np.diff(bounds_s)[i] / n_i
        seg_right[offsets[i]:offsets[i + 1]] = i
    s[-1] = 1.0
    seg_right[-1] = -1
    seg_left = np.concatenate(([0], seg_right[1:-1], [len(counts) - 1]))
    seg_left[offsets[1:-1]] = np.arange(len(counts) - 1)
    ds = np.diff(bounds_s) / counts
    nudge = _INWARD * ds
    s_right = s.copy()
    s_right[offsets[:-1]] += nudge
    s_left = s.copy()
    s_left[offsets[1:]] -= nudge
    tab_right, tab_left = _tables(task, s_right), _tables(task, s_left)
    bounds = _bounds(task.arm)
    tool = math.inf if task.path_speed_limit is None else task.path_speed_limit / task.path.length
    seg_dv = np.where(seg_right >= 0, 2 * ds[seg_right] / dt, 0.0)
    seg_end = np.where(seg_right >= 0, offsets[seg_right + 1], -1)
    speed_cap = _largest_speed(task)
    seg_kmax = np.where(seg_right >= 0, np.floor(speed_cap / np.maximum(seg_dv, 1e-300)), 0)
    seg_kmax = seg_kmax.astype(np.int64)
    kmax = int(seg_kmax.max())
    waits = np.zeros(n_pos, bool)
    waits[offsets] = True
    src, dst, mid = _steps(n_pos, kmax, seg_end.astype(np.int64), seg_dv, seg_kmax, tab_right,
                           tab_left, bounds, float(tool), float(dt), waits)
    n_dense = n_pos * (kmax + 1)
    start, goal = 0, (n_pos - 1) * (kmax + 1)
    fwd = _bfs(n_dense, start, src, dst)
    bwd = _bfs(n_dense, goal, dst, src)
    keep = (fwd < _UNREACHED) & (bwd < _UNREACHED)
    if not keep[goal]:
        raise ValueError(f"{task.name}: the goal is not reachable on the lattice")
    index = np.full(n_dense, -1, np.int64)
    index[keep] = np.arange(int(keep.sum()))
    ok = keep[src] & keep[dst]
    e_src, e_dst, e_mid = index[src[ok]], index[dst[ok]], mid[ok]
    order = np.argsort(e_src, kind="stable")
    dense = np.flatnonzero(keep)
    quarter = np.repeat(s[:-1], 4) + np.tile(np.arange(4), n_pos - 1) * np.repeat(ds[
        seg_right[:-1]], 4) / 4
    return RobotLattice(
        s=s, s_quarter=np.append(quarter, 1.0), pos=dense // (kmax + 1),
        speed=(dense % (kmax + 1)) * seg_dv[dense // (kmax + 1)], start=int(index[start]),
        goal=int(index[goal]),
        succ_ptr=np.searchsorted(e_src[order], np.arange(len(dense) + 1)).astype(np.int64),
        succ=e_dst[order].astype(np.int64), succ_mid=e_mid[order].astype(np.int64),
        h=bwd[keep].astype(np.int64), corners=corners)


def solo_steps(lattice: RobotLattice) -> int:
    """The robot's least number of steps from its start to its goal on its own lattice."""
    return int(lattice.h[lattice.start])


# ----------------------------------------------------------------------- collision tables
def _free_table(space: CoordinationSpace, lat: tuple[RobotLattice, RobotLattice],
                margin: float, stride: int = 8) -> np.ndarray:
    """free[q1, q2]: sampled distance > margin at the quarter-lattice points (4P1+1, 4P2+1).

    The distance is sampled on every ``stride``-th quarter point first; a point whose
    nearest coarse sample decides it with room to spare (|d − margin| more than the most
    the distance can change in between, by the arms' point speed bounds L_r per unit s) is
    decided by it, and every other point is sampled itself. The table equals sampling
    every point (no certificate between points is used).
    """
    sq = [lt.s_quarter for lt in lat]
    coarse = [np.unique(np.append(np.arange(0, len(q), stride), len(q) - 1)) for q in sq]
    g1, g2 = np.meshgrid(sq[0][coarse[0]], sq[1][coarse[1]], indexing="ij")
    dc = space.distance(g1.ravel(), g2.ravel()).distance.reshape(g1.shape)
    near, slack = [], []
    for q, c, path in zip(sq, coarse, space.paths, strict=True):
        k = np.clip(np.searchsorted(c, np.arange(len(q))), 1, len(c) - 1)
        k = np.where(np.abs(q[c[k - 1]] - q) <= np.abs(q[c[k]] - q), k - 1, k)
        near.append(k)
        # 1.01: room for rounding in the distance computation
        slack.append(1.01 * path.point_speed_bound() * np.abs(q[c[k]] - q) + 1e-12)
    d = dc[np.ix_(near[0], near[1])]
    room = slack[0][:, None] + slack[1][None, :]
    free = d - room > margin
    unsure = np.nonzero((d - room <= margin) & (d + room > margin))
    if len(unsure[0]):
        free[unsure] = space.distance(sq[0][unsure[0]], sq[1][unsure[1]]).distance > margin
    return free


# ----------------------------------------------------------------------- joint search
@nb.njit(cache=True)
def _joint_search(p1, s1, m1, h1, pos1, start1, goal1, p2, s2, m2, h2, pos2, start2, goal2,
                  free, n_max, visited, max_visited):  # pragma: no cover
    """BFS over joint states i1 * S2 + i2: (steps, visited count, the joint states' path).

    Steps −1: no motion within ``n_max`` steps; −2: more than ``max_visited`` states.
    """
    n2 = len(h2)
    layer = np.empty(1, np.int64)
    layer[0] = start1 * n2 + start2
    visited[layer[0] >> 3] |= np.uint8(1 << (layer[0] & 7))
    layers = [layer]
    parents = [np.full(1, -1, np.int64)]
    count = 1
    goal = goal1 * n2 + goal2
    n = 0
    while n < n_max and len(layer) > 0:
        cap = max(1024, 2 * len(layer))
        nxt = np.empty(cap, np.int64)
        par = np.empty(cap, np.int64)
        size = 0
        found = -1
        for idx in range(len(layer)):
            x = layer[idx]
            i1 = x // n2
            i2 = x - i1 * n2
            for e1 in range(p1[i1], p1[i1 + 1]):
                t1 = s1[e1]
                if n + 1 + h1[t1] > n_max:
                    continue
                q1 = m1[e1]
                b1 = 4 * pos1[t1]
                for e2 in range(p2[i2], p2[i2 + 1]):
                    t2 = s2[e2]
                    if n + 1 + h2[t2] > n_max:
                        continue
                    y = t1 * n2 + t2
                    byte = y >> 3
                    bit = np.uint8(1 << (y & 7))
                    if visited[byte] & bit:
                        continue
                    if not free[b1, 4 * pos2[t2]] or not free[q1, m2[e2]]:
                        continue
                    visited[byte] |= bit
                    if size == cap:
                        cap *= 2
                        nxt = np.resize(nxt, cap)
                        par = np.resize(par, cap)
                    nxt[size] = y
                    par[size] = idx
                    size += 1
                    if y == goal:
                        found = size - 1
        count += size
        if count > max_visited:
            return -2, count, np.empty(0, np.int64)
        n += 1
        layer = nxt[:size].copy()
        layers.append(layer)
        parents.append(par[:size].copy())
        if found >= 0:
            trail = np.empty(n + 1, np.int64)
            k = found
            for j in range(n, -1, -1):
                trail[j] = layers[j][k]
                k = parents[j][k]
            return n, count, trail
    return -1, count, np.empty(0, np.int64)


def oracle(scenario, dt: float, levels: int = 12, upper: float | None = None,
           memory_bytes: float = 2e9) -> OracleResult:
    """The least makespan of the scenario on the lattice of ``dt`` and ``levels``.

    Args:
        scenario: The scenario (two 2-link arms without friction or torque–speed lines).
        dt: Time step [s].
        levels: Target number of velocity levels per robot (see :func:`robot_lattice`).
        upper: An upper bound of the lattice makespan [s] (e.g. 1.3 × a known feasible
            makespan), for pruning; joint states that cannot reach the goal by then are
            dropped. None: no bound (exact but slower).
        memory_bytes: Cap on the memory of the search [bytes]: the visited bitset and the
            collision table are estimated before the search (ValueError if over), the
            layers kept for the motion (16 bytes a visited state) are counted during it.

    Returns:
        The :class:`OracleResult`.

    Raises:
        ValueError: The lattice is too large, or no lattice motion exists within ``upper``.
    """
    lat = (robot_lattice(scenario.robots[0], dt, levels),
           robot_lattice(scenario.robots[1], dt, levels))
    joint = lat[0].n_states * lat[1].n_states
    quarter = len(lat[0].s_quarter) * len(lat[1].s_quarter)
    if joint / 8 + quarter > memory_bytes:
        raise ValueError(f"joint lattice of {lat[0].n_states} × {lat[1].n_states} states and "
                         f"{quarter} quarter points exceeds {memory_bytes:.3g} bytes")
    space = CoordinationSpace(scenario)
    margin = float(scenario.safety_margin)
    free = _free_table(space, lat, margin)
    if not free[0, 0]:
        raise ValueError("the robots collide at their start")
    n_max = 2**31 - 1 if upper is None else math.floor(upper / dt + 1e-9)
    visited = np.zeros(joint // 8 + 1, np.uint8)
    a, b = lat
    steps, count, trail = _joint_search(
        a.succ_ptr, a.succ, a.succ_mid, a.h, a.pos, a.start, a.goal,
        b.succ_ptr, b.succ, b.succ_mid, b.h, b.pos, b.start, b.goal, free, n_max, visited,
        int((memory_bytes - joint / 8 - quarter) // 16))
    if steps == -2:
        raise ValueError(f"the search visited over {count} joint states, more than "
                         f"{memory_bytes:.3g} bytes hold; give a tighter upper bound")
    if steps < 0:
        raise ValueError(f"no lattice motion within {upper} s ({count} joint states visited)")
    i1, i2 = trail // b.n_states, trail % b.n_states
    return OracleResult(
        makespan=steps * dt, steps=steps, dt=dt, t=np.arange(steps + 1) * dt,
        s=np.stack((a.s[a.pos[i1]], b.s[b.pos[i2]])),
        speed=np.stack((a.speed[i1], b.speed[i2])), visited=int(count), lattices=lat)
