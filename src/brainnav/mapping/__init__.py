"""Parietal Spatial Builder: the dual map (coordinate map + topological map)."""

from brainnav.mapping.dual_map import DualMap
from brainnav.mapping.free_space import FreeSpaceBelief
from brainnav.mapping.state import Candidate, EdgeKind, MapState, PlaceInfo

__all__ = ["Candidate", "DualMap", "EdgeKind", "FreeSpaceBelief", "MapState", "PlaceInfo"]
