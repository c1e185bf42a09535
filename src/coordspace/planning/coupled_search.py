"""The compiled kernels of the coupled search (:mod:`coordspace.planning.coupled`).

A robot's lattice state is (m, k): position index m, speed level k; its id is m·(K + 1) + k.
Successors are in CSR form (``ptr``, ``succ``) over the ids.
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["band_search", "robot_successors", "steps_to_goal"]


@njit(cache=True)
def _admissible(A, B, C, lo, hi, m, a, x):  # pragma: no cover - compiled
    """Every row ℓ ≤ A a + B x + C ≤ h at lattice point m (relative slack 1e-9)."""
    for j in range(A.shape[1]):
        value = A[m, j] * a + B[m, j] * x + C[m, j]
        slack = 1e-9 * max(abs(lo[j]), abs(hi[j]), 1.0)
        if value < lo[j] - slack or value > hi[j] + slack:
            return False
    return True


@njit(cache=True)
def _acceleration_range(A, B, C, lo, hi, m, x):  # pragma: no cover - compiled
    """The accelerations a with every row ℓ ≤ A a + B x + C ≤ h at point m (lo > hi: none)."""
    a_lo, a_hi = -np.inf, np.inf
    for j in range(A.shape[1]):
        rest = B[m, j] * x + C[m, j]
        coef = A[m, j]
        if abs(coef) < 1e-12:
            if rest < lo[j] - 1e-9 * max(abs(lo[j]), 1.0) or rest > hi[j] + 1e-9 * max(
                    abs(hi[j]), 1.0):
                return 1.0, -1.0
            continue
        p, q = (lo[j] - rest) / coef, (hi[j] - rest) / coef
        if coef < 0:
            p, q = q, p
        a_lo, a_hi = max(a_lo, p), min(a_hi, q)
    return a_lo, a_hi


@njit(cache=True)
def _steps(right, left, lo, hi, x_max, dv, seg_end, rest, levels, dt, m, k, out,
           fill):  # pragma: no cover - compiled
    """The admissible steps from state (m, k): written to ``out`` if ``fill``; their count."""
    K1 = levels + 1
    v = k * dv[m]
    if v * v > x_max[m] * (1 + 1e-9) or (k > 0 and rest[m]):
        return 0
    a_lo, a_hi = _acceleration_range(right[0], right[1], right[2], lo, hi, m, v * v)
    if a_lo > a_hi:
        return 0
    unit = dv[m] / dt if dv[m] > 0 else np.inf
    first = k + int(np.ceil(a_lo / unit - 1e-9)) if np.isfinite(a_lo) else 0
    last = k + int(np.floor(a_hi / unit + 1e-9)) if np.isfinite(a_hi) else levels
    count = 0
    for k2 in range(max(first, 0), min(last, levels) + 1):
        m2 = m + k + k2
        if m2 > seg_end[m] or (m2 == seg_end[m] and k2 > 0):
            break  # past the segment's end, or at it without stopping
        v2 = k2 * dv[m]
        if v2 * v2 > x_max[m2] * (1 + 1e-9):
            continue
        a = (k2 - k) * dv[m] / dt
        if not _admissible(right[0], right[1], right[2], lo, hi, m, a, v * v):
            continue
        if not _admissible(left[0], left[1], left[2], lo, hi, m2, a, v2 * v2):
            continue
        if fill:
            out[count] = m2 * K1 + k2
        count += 1
    return count


@njit(cache=True)
def robot_successors(right, left, lo, hi, x_max, dv, seg_end, rest, levels,
                     dt):  # pragma: no cover - compiled
    """One robot's admissible steps (m, k) → (m + k + k′, k′), in CSR form.

    Args:
        right: (A, B, C) at the lattice points seen leaving them, each (M + 1, R).
        left: The same seen arriving (they differ at the corners).
        lo: Lower bounds of the rows, shape (R,).
        hi: Upper bounds of the rows, shape (R,).
        x_max: Largest ṡ² at each point, shape (M + 1,).
        dv: Speed unit of the segment leaving each point, shape (M + 1,).
        seg_end: Index of the end of the segment leaving each point (its own for the goal).
        rest: Whether each point is a rest point (start, corner, goal): at rest there.
        levels: K, the largest speed level.
        dt: Time step [s].

    A step stays in its segment and arrives at the segment's end at rest; its acceleration
    (k′ − k) dv / dt meets every row at both its ends, and both speeds meet x_max. Counted
    first, then stored (a state has a few steps, not K).
    """
    M = x_max.shape[0] - 1
    K1 = levels + 1
    ptr = np.zeros(K1 * (M + 1) + 1, dtype=np.int64)
    none = np.empty(0, dtype=np.int64)
    for m in range(M + 1):
        for k in range(K1):
            ptr[m * K1 + k + 1] = ptr[m * K1 + k] + _steps(
                right, left, lo, hi, x_max, dv, seg_end, rest, levels, dt, m, k, none, False)
    succ = np.empty(ptr[-1], dtype=np.int64)
    for m in range(M + 1):
        for k in range(K1):
            i = m * K1 + k
            _steps(right, left, lo, hi, x_max, dv, seg_end, rest, levels, dt, m, k,
                   succ[ptr[i]:ptr[i + 1]], True)
    return ptr, succ


@njit(cache=True)
def steps_to_goal(ptr, succ, goal):  # pragma: no cover - compiled
    """Least number of steps from each state to ``goal`` (−1: never), by backward BFS."""
    n = ptr.shape[0] - 1
    # reverse edges
    indeg = np.zeros(n + 1, dtype=np.int64)
    for a in range(n):
        for p in range(ptr[a], ptr[a + 1]):
            indeg[succ[p] + 1] += 1
    rptr = np.cumsum(indeg)
    fill = rptr[:-1].copy()
    rsucc = np.empty(succ.shape[0], dtype=np.int64)
    for a in range(n):
        for p in range(ptr[a], ptr[a + 1]):
            b = succ[p]
            rsucc[fill[b]] = a
            fill[b] += 1
    dist = np.full(n, -1, dtype=np.int64)
    queue = np.empty(n, dtype=np.int64)
    dist[goal] = 0
    queue[0] = goal
    head, tail = 0, 1
    while head < tail:
        b = queue[head]
        head += 1
        for p in range(rptr[b], rptr[b + 1]):
            a = rsucc[p]
            if dist[a] < 0:
                dist[a] = dist[b] + 1
                queue[tail] = a
                tail += 1
    return dist


@njit(cache=True)
def band_search(ptr, succ, togo, levels, cell, lo, hi, goal, max_steps,
                cap):  # pragma: no cover - compiled
    """One robot's earliest arrival at its goal in a band of cells that moves with time.

    Breadth-first in time: layer n holds the states the robot can be in at t = n·dt, each
    once per layer (the band moves, so a state may recur in later layers).

    Args:
        ptr: CSR offsets of the robot's steps (:func:`robot_successors`); its start is
            state 0.
        succ: The steps' end states.
        togo: Its least steps to its goal (:func:`steps_to_goal`).
        levels: K + 1 (state id = m·(K + 1) + k).
        cell: Map cell of each lattice position along this robot's axis, shape (M + 1,).
        lo: Per layer n ≥ 1 (index n; the last holds for every later layer): the step
            to layer n must start in a cell above ``lo[n]``.
        hi: The same: the step to layer n must end in a cell below ``hi[n]``.
        goal: The goal's state id.
        max_steps: No motion longer than this is searched.
        cap: Most layer entries stored (8 bytes each; the states' ids fit in 32 bits).

    Returns:
        (index of the goal's entry, −1: none within ``max_steps``, −2: over ``cap``), the
        state id and the parent entry of every entry.
    """
    n_ids = ptr.shape[0] - 1
    stamp = np.full(n_ids, -1, dtype=np.int32)
    codes = np.empty(cap, dtype=np.int32)
    parent = np.empty(cap, dtype=np.int32)
    codes[0] = 0
    parent[0] = -1
    count, begin, end = 1, 0, 1
    last = lo.shape[0] - 1
    for n in range(max_steps):
        low, high = lo[min(n + 1, last)], hi[min(n + 1, last)]
        for idx in range(begin, end):
            a = codes[idx]
            if cell[a // levels] <= low:
                continue
            for p in range(ptr[a], ptr[a + 1]):
                b = succ[p]
                if togo[b] < 0 or n + 1 + togo[b] > max_steps or stamp[b] == n + 1:
                    continue
                if cell[b // levels] >= high:
                    continue
                stamp[b] = n + 1
                if count == cap:
                    return -2, codes[:count], parent[:count]
                codes[count] = b
                parent[count] = idx
                count += 1
                if b == goal:
                    return count - 1, codes[:count], parent[:count]
        begin, end = end, count
        if begin == end:
            break
    return -1, codes[:count], parent[:count]
