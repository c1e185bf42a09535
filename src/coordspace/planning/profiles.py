"""Each robot's solo arrival times t*_r(s), and the order constraints of the map's cells.

Shared by the mixed orders (:mod:`.mixed`), the relaxation bound (:mod:`.relaxation`) and the
coupled search (:mod:`.coupled`), which starts from the motion of the relaxation through the
cells: each robot at its solo speed, pausing wherever the cells' order constraints ask.
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage

from coordspace.cspace import FREE
from coordspace.planning.precedence import ChainGraph, precedence_edges
from coordspace.planning.solo import SoloMotion

__all__ = ["PROFILE_SAMPLES", "ArrivalProfiles", "cell_points", "pause_positions"]

#: Time samples of each solo motion for t*_r(s).
PROFILE_SAMPLES = 20001


class ArrivalProfiles:
    """Each robot's solo arrival time t*_r(s) and its rest points."""

    def __init__(self, solos: tuple[SoloMotion, SoloMotion]):
        self.solos = solos
        self.s, self.t, self.rest_s, self.rest_t = [], [], [], []
        for solo in solos:
            tr = solo.trajectory
            t = np.unique(np.concatenate((np.linspace(0.0, tr.duration, PROFILE_SAMPLES),
                                          tr.t)))
            s = tr.solution.state_at(t)[0]
            self.s.append(np.maximum.accumulate(s))
            self.t.append(t)
            stops = np.asarray(tr.system.stops, dtype=float)
            k = np.searchsorted(tr.solution.sigma, stops)
            self.rest_s.append(tr.solution.sigma[k])
            self.rest_t.append(tr.t[k])
        self.optimum = tuple(solo.optimum for solo in solos)

    def arrival(self, robot: int, s: np.ndarray) -> np.ndarray:
        """t*_r(s) [s], the time the solo motion is at s.

        Interpolated on the dense samples, then three Newton steps on σ(t) − s where the
        solo is not near rest (to ~1e-12 s there; near a stop, within a sample step).
        """
        s = np.asarray(s, dtype=float)
        ts, ss = self.t[robot], self.s[robot]
        t = np.interp(s, ss, ts)
        sol = self.solos[robot].trajectory.solution
        for _ in range(3):
            sigma, speed, _, _ = sol.state_at(t)
            moving = speed > 1e-6 * max(float(np.max(speed, initial=0.0)), 1e-300)
            step = np.where(moving, (sigma - s) / np.where(moving, speed, 1.0), 0.0)
            t = np.clip(t - step, 0.0, ts[-1])
        return t

    def rest_index(self, robot: int, s: np.ndarray, inclusive: bool) -> np.ndarray:
        """Index of the last rest point (0: the start) before s, or at s if ``inclusive``.

        -1 where there is none (s = 0, not inclusive).
        """
        points = np.concatenate(([0.0], self.rest_s[robot]))
        side = "right" if inclusive else "left"
        return np.searchsorted(points, s, side=side) - 1


def cell_points(cmap) -> list[tuple[np.ndarray, np.ndarray]]:
    """Per map component (largest first): its cells' corners (a1, b0) and (a0, b1).

    Robot 1 first at a cell [a0, a1] × [b0, b1]: robot 1 must leave a1 before robot 2
    reaches b0; robot 2 first: robot 2 must leave b1 before robot 1 reaches a0.
    """
    dmap, cert = cmap.distance_map, cmap.certificate
    labels, _ = ndimage.label(cert.status != FREE, structure=np.ones((3, 3), dtype=int))
    out = []
    for comp in cmap.components:
        i, j = np.nonzero(labels == comp.label)
        out.append((np.column_stack((dmap.s1[i + 1], dmap.s2[j])),
                    np.column_stack((dmap.s1[i], dmap.s2[j + 1]))))
    return out


def pause_positions(cmap, profiles: ArrivalProfiles, leaders: tuple[int, ...],
                    times: np.ndarray, buffer: float = 0.0
                    ) -> tuple[np.ndarray, np.ndarray] | None:
    """Both robots' positions at ``times`` on the cells' relaxation of an assignment.

    Each robot runs its solo optimum and pauses (at full speed: not a motion it can
    execute) just where the least lags W_r keep the cells of every component in the
    assignment's order: lag W_r[k] from grid point k on, over the map's grid. Each order
    constraint holds with ``buffer`` [s] to spare (the least lags touch the cells).

    Returns:
        Positions (s1, s2) at ``times`` [s], each of the shape of ``times``; None where the
        assignment is infeasible on the cells.
    """
    dmap = cmap.distance_map
    grids = (dmap.s1, dmap.s2)
    graph = ChainGraph((len(grids[0]), len(grids[1])))

    def index_of(robot, s, leaving):
        k = np.searchsorted(grids[robot], s)  # grid index of s (a grid value)
        return graph.node(robot, k if leaving else k - 1)

    systems = []
    for (first, second), lead in zip(cell_points(cmap), leaders, strict=True):
        system = precedence_edges(first if lead == 0 else second, lead, profiles, index_of)
        if system is None:
            return None
        systems.append((system[0], system[1] + buffer))
    x = graph.solve(systems)
    if x is None:
        return None
    out = []
    for r in (0, 1):
        lag = x[graph.start[r]:graph.start[r] + len(grids[r])]
        s, t = profiles.s[r], profiles.t[r]
        k = np.clip(np.searchsorted(grids[r], s, side="right") - 1, 0, len(lag) - 1)
        before = np.concatenate(([0.0], lag[:-1]))
        # solo samples shifted by their lag, and each grid point's arrival and leaving
        t_all = np.concatenate((t + lag[k], profiles.arrival(r, grids[r]) + before,
                                profiles.arrival(r, grids[r]) + lag))
        s_all = np.concatenate((s, grids[r], grids[r]))
        order = np.lexsort((s_all, t_all))
        t_all, s_all = np.maximum.accumulate(t_all[order]), np.maximum.accumulate(s_all[order])
        out.append(np.interp(times, t_all, s_all))
    return out[0], out[1]
