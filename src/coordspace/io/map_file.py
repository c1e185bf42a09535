"""``map.npz``: a coordination-space map as numpy arrays (compressed)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from coordspace.io.atomic import atomic_path

__all__ = ["MAP_FORMAT", "write_map_npz"]

MAP_FORMAT = "coordspace-map/1"
"""The ``format`` entry of map.npz."""


def write_map_npz(path: str | Path, distance_map, certificate) -> Path:
    """Write ``map.npz``, whole or not at all.

    Arrays: ``s1`` (R1,), ``s2`` (R2,), ``distance`` [m] (R1, R2), ``closest_pair`` (R1, R2:
    index i·n2 + j of the closest link pair), ``n_links``, ``safety_margin`` [m],
    ``lipschitz`` [m], ``cell_status`` and ``cell_lower_bound`` [m] (R1 − 1, R2 − 1),
    ``format``.
    """
    d, c = distance_map, certificate
    with atomic_path(path) as tmp:
        np.savez_compressed(tmp, format=np.array(MAP_FORMAT), s1=d.s1, s2=d.s2,
                            distance=d.distance, closest_pair=d.closest_pair,
                            n_links=np.array(d.n_links), safety_margin=d.safety_margin,
                            lipschitz=np.array(d.lipschitz), cell_status=c.status,
                            cell_lower_bound=c.lower_bound)
    return Path(path)
