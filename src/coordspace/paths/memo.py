"""A memo of per-point results keyed by the exact value of the path parameter s.

The coordination space asks for a robot's configuration at the same s many times (cell
corners shared by neighbouring cells, the same curve sampled for several delays, the time
scaling's grid in several passes). A joint path whose points cost a Newton solve each
(:class:`~coordspace.paths.joint3d.UrdfArmPath`) keeps them here, in a hash table on the bits
of s (compiled; open addressing), so that a repeated s costs a look-up, not a solve.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numba import njit

__all__ = ["MEMO_BYTES", "PointMemo"]

#: Default largest memory held by one memo's rows [bytes].
MEMO_BYTES = 32 * 2**20
_EMPTY = -1  # a NaN's bit pattern: never the key of a finite s


@njit(cache=True)
def _slot(key, mask):  # pragma: no cover - numba
    h = np.uint64(key) * np.uint64(0x9E3779B97F4A7C15)
    return np.int64((h >> np.uint64(32)) & np.uint64(mask))


@njit(cache=True)
def _lookup(table_keys, table_rows, keys, out):  # pragma: no cover - numba
    """out[i]: the row stored for keys[i], or −1."""
    mask = table_keys.shape[0] - 1
    for i in range(keys.shape[0]):
        k = keys[i]
        j = _slot(k, mask)
        out[i] = -1
        while table_keys[j] != -1:
            if table_keys[j] == k:
                out[i] = table_rows[j]
                break
            j = (j + 1) & mask


@njit(cache=True)
def _insert(table_keys, table_rows, keys, rows):  # pragma: no cover - numba
    """Store rows[i] for keys[i] (distinct keys not yet stored; the table has room)."""
    mask = table_keys.shape[0] - 1
    for i in range(keys.shape[0]):
        k = keys[i]
        j = _slot(k, mask)
        while table_keys[j] != -1 and table_keys[j] != k:
            j = (j + 1) & mask
        table_keys[j] = k
        table_rows[j] = rows[i]


def _keys(s: np.ndarray) -> np.ndarray:
    """The int64 bits of s (−0.0 as 0.0)."""
    return np.ascontiguousarray(np.asarray(s, dtype=np.float64) + 0.0).view(np.int64)


class PointMemo:
    """Rows of ``width`` floats per value of s, computed once and looked up after.

    Each row must be a function of its s alone. Not for several threads at once.

    Args:
        width: Floats per row.
        max_bytes: Largest memory of the rows; the memo starts afresh when a new batch would
            exceed it.
    """

    def __init__(self, width: int, max_bytes: int = MEMO_BYTES):
        self.width = int(width)
        self._limit = max(1, int(max_bytes) // (8 * self.width))
        self.clear()

    def clear(self) -> None:
        """Forget every row."""
        self._table_keys = np.full(1024, _EMPTY, dtype=np.int64)
        self._table_rows = np.zeros(1024, dtype=np.int64)
        self._rows = np.empty((0, self.width))
        self._count = 0

    def __len__(self) -> int:
        return self._count

    def __getstate__(self) -> dict:
        return {"width": self.width, "_limit": self._limit}  # rows are not worth pickling

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        self.clear()

    def lookup(self, s: np.ndarray) -> np.ndarray:
        """The row index of each s (N,) in the memo, −1 where it is not stored."""
        keys = _keys(np.atleast_1d(s))
        out = np.empty(len(keys), dtype=np.int64)
        _lookup(self._table_keys, self._table_rows, keys, out)
        return out

    def get(self, s: np.ndarray, compute: Callable[[np.ndarray], np.ndarray]) -> np.ndarray:
        """The rows at ``s`` (N,), (N, width): stored ones looked up, the others computed.

        Args:
            s: Path parameters, (N,).
            compute: Rows (K, width) at K distinct, sorted new values of s (K,).
        """
        s = np.asarray(s, dtype=float)
        idx = self.lookup(s)
        missing = idx < 0
        if not missing.any():
            return self._rows[idx]
        new, inverse = np.unique(s[missing], return_inverse=True)
        rows = np.asarray(compute(new), dtype=float).reshape(len(new), self.width)
        out = np.empty((len(s), self.width))
        out[~missing] = self._rows[idx[~missing]]
        out[missing] = rows[inverse.ravel()]
        self._store(new, rows)
        return out

    def put(self, s: np.ndarray, rows: np.ndarray) -> None:
        """Store rows (K, width) at distinct values of s (K,) (those already stored are kept)."""
        s = np.asarray(s, dtype=float)
        new = self.lookup(s) < 0
        if new.any():
            self._store(s[new], np.asarray(rows, dtype=float).reshape(len(s), self.width)[new])

    def _store(self, s: np.ndarray, rows: np.ndarray) -> None:
        """Append rows at distinct s not yet stored."""
        if len(s) > self._limit:
            return
        if self._count + len(s) > self._limit:
            self.clear()
        end = self._count + len(s)
        if end > len(self._rows):  # grow geometrically
            grown = np.empty((min(max(2 * len(self._rows), end, 1024), self._limit), self.width))
            grown[:self._count] = self._rows[:self._count]
            self._rows = grown
        if 2 * end > len(self._table_keys):  # keep the table at most half full
            self._rehash(end)
        self._rows[self._count:end] = rows
        _insert(self._table_keys, self._table_rows, _keys(s),
                np.arange(self._count, end, dtype=np.int64))
        self._count = end

    def _rehash(self, count: int) -> None:
        size = len(self._table_keys)
        while 2 * count > size:
            size *= 2
        used = self._table_keys != _EMPTY
        keys, rows = self._table_keys[used], self._table_rows[used]
        self._table_keys = np.full(size, _EMPTY, dtype=np.int64)
        self._table_rows = np.zeros(size, dtype=np.int64)
        _insert(self._table_keys, self._table_rows, keys, rows)
