"""Parietal Spatial Builder: the dual map (coordinate map + topological map)."""

from brainnav.mapping.dual_map import Candidate, DualMap, MapState, PlaceInfo

__all__ = ["Candidate", "DualMap", "MapState", "PlaceInfo"]
