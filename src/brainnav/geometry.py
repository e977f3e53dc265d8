"""Plane geometry shared by the simulator and the judge: pure functions of numpy arrays.

It lives outside ``brainnav.sim`` so that judging an episode from its log (``brainnav.goals``)
needs no simulator, and imports nothing of BrainNav.
"""

from __future__ import annotations

import numpy as np

__all__ = ["rectangle_distance"]


def rectangle_distance(points: np.ndarray, corners: np.ndarray) -> np.ndarray:
    """Distance from each point (N, 2) to a filled rectangle given by 4 corners in order.

    Zero inside. Works for any corner order that walks round the rectangle (as
    ``WallBox.corners()`` and ``PlacedObject.footprint()`` do).
    """
    corners = np.asarray(corners, dtype=float)
    centre = corners.mean(axis=0)
    edge_u, edge_v = corners[1] - corners[0], corners[3] - corners[0]
    half_u, half_v = np.linalg.norm(edge_u) / 2, np.linalg.norm(edge_v) / 2
    unit_u = edge_u / max(2 * half_u, 1e-12)
    unit_v = edge_v / max(2 * half_v, 1e-12)
    rel = np.asarray(points, dtype=float) - centre
    du = np.maximum(np.abs(rel @ unit_u) - half_u, 0.0)
    dv = np.maximum(np.abs(rel @ unit_v) - half_v, 0.0)
    return np.asarray(np.hypot(du, dv))
