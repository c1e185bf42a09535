r"""The pieces of smooth torque that the open loop integrates, one robot's plan at a time.

:mod:`coordspace.verify.simulate` restarts its integration at every sample and at every
switch so that each piece sees a smooth torque. This module builds those pieces: every step
of the export (between samples t[k] and t[k+1], [s]) is split at the torque switches of
:func:`~coordspace.verify.torque_model.step_torques` and, where the arm has Coulomb friction,
at the instants where the *planned* velocity crosses zero (the friction takes the planned
velocity's sign, see :mod:`coordspace.verify.simulate`). A step without either is one piece
of the linear torque between its samples.

Private helpers of :mod:`coordspace.verify.simulate` (re-exported there).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

from coordspace.robots.protocol import Robot
from coordspace.verify.open_loop_records import TorquePieces
from coordspace.verify.plan_file import RobotMotion
from coordspace.verify.torque_model import step_torques

__all__: list[str] = []


def _coulomb_cuts(arm: Robot, t0: float, h: float, v0: np.ndarray,
                  v1: np.ndarray) -> list[float]:
    """Instants [s] inside a step where a planned velocity with Coulomb friction crosses 0."""
    cross = (v0 * v1 < 0) & (np.asarray(arm.coulomb_friction) > 0)
    return [float(t0 + h * v0[j] / (v0[j] - v1[j])) for j in np.flatnonzero(cross)]


@dataclass(frozen=True)
class _Pieces:
    """The pieces of smooth torque of one robot's plan, in time order (P pieces).

    On piece p the applied torque is base + slope (t − reference) and the Coulomb friction
    is ``coulomb`` (the planned velocity's sign); ``sample`` is the sample index at the
    piece's end where that is a sample, else −1.

    Attributes:
        starts: Start of each piece [s], shape (P,).
        ends: End of each piece [s], shape (P,).
        base: Applied torque at ``reference`` [N m], shape (P, n).
        slope: Its rate [N m/s], shape (P, n).
        reference: The instant where the torque is ``base`` [s], shape (P, n).
        coulomb: Coulomb friction with the planned velocity's sign [N m], shape (P, n).
        sample: Sample index at the piece's end, −1 inside a step, shape (P,), int64.
        step: The step (index of its first sample) the piece lies in, shape (P,), int64.
    """

    starts: np.ndarray
    ends: np.ndarray
    base: np.ndarray
    slope: np.ndarray
    reference: np.ndarray
    coulomb: np.ndarray
    sample: np.ndarray
    step: np.ndarray

    def torque(self, chunk: slice) -> TorquePieces:
        """The pieces ``chunk`` as the compiled open loop takes them (contiguous arrays)."""
        return TorquePieces(*(np.ascontiguousarray(x[chunk], dtype=float)
                              for x in (self.starts, self.ends, self.base, self.slope,
                                        self.reference, self.coulomb)),
                            np.ascontiguousarray(self.sample[chunk], dtype=np.int64))


def _pieces(arm: Robot, t: np.ndarray, robot: RobotMotion) -> _Pieces:
    """Split every step at its torque switches and Coulomb sign changes (see the notes).

    A step without either (almost all of them) is one piece of the linear torque, built for
    all such steps at once; the others are split one by one.

    Args:
        arm: The robot model (its Coulomb friction [N m] decides the sign splits).
        t: The sample instants [s], shape (N,).
        robot: The robot's samples (q̇ [rad/s] and τ [N m], shape (N, n)).

    Returns:
        The pieces, ordered by step and then by start.
    """
    coulomb = np.asarray(arm.coulomb_friction, dtype=float)
    has_coulomb = bool(np.any(coulomb > 0))
    model = step_torques(arm, t, robot)
    v = robot.dq
    special = np.array([np.any(np.isfinite(m.switch)) or m.pulse is not None for m in model])
    if has_coulomb:
        special |= np.any((v[:-1] * v[1:] < 0) & (coulomb > 0), axis=1)
    plain = np.flatnonzero(~special)
    h = np.diff(t)[plain, None]
    tau = robot.tau
    middle = np.sign(v[plain] + 0.5 * (v[plain + 1] - v[plain]))  # the planned sign
    parts = [(t[plain], t[plain + 1], tau[plain], (tau[plain + 1] - tau[plain]) / h,
              np.broadcast_to(t[plain, None], tau[plain].shape), coulomb * middle,
              plain + 1, plain)]
    rows: list[tuple] = []
    for k in np.flatnonzero(special):
        torque = model[k]
        h_k = torque.t1 - torque.t0
        v0, v1 = v[k], v[k + 1]
        cuts = torque.cuts + (_coulomb_cuts(arm, torque.t0, h_k, v0, v1) if has_coulomb else [])
        edges = [torque.t0, *sorted(c for c in cuts if torque.t0 < c < torque.t1), torque.t1]
        spans = [(a, b) for a, b in itertools.pairwise(edges) if b > a]
        for i, (start, end) in enumerate(spans):
            centre = (start + end) / 2
            base, slope, reference = torque.piece(centre)
            # Coulomb friction with the planned velocity's sign on this piece (see the notes)
            sign = np.sign(v0 + (centre - torque.t0) / h_k * (v1 - v0))
            rows.append((start, end, base, slope, reference, coulomb * sign,
                         k + 1 if i == len(spans) - 1 else -1, k))
    if rows:
        columns = list(zip(*rows, strict=True))
        parts.append(tuple(np.array(c) for c in columns))
    joined = [np.concatenate([np.asarray(p[i]) for p in parts]) for i in range(8)]
    order = np.lexsort((joined[0], joined[7]))  # by step, then by start
    starts, ends, base, slope, reference, friction, sample, step = (x[order] for x in joined)
    return _Pieces(starts, ends, base, slope, reference, friction,
                   sample.astype(np.int64), step.astype(np.int64))
