"""The perceiver interface and the text a perception is summarised as."""

from __future__ import annotations

from brainnav.interfaces import Perceiver
from brainnav.types import PerceivedObject, ViewPerception

__all__ = ["Perceiver", "describe_object", "describe_view", "side_words"]


def side_words(bearing: float) -> str:
    """Plain words for a bearing within a view."""
    if abs(bearing) <= 8:
        return "straight ahead"
    side = "right" if bearing > 0 else "left"
    return f"slightly {side}" if abs(bearing) <= 20 else f"to the {side}"


def describe_object(obj: PerceivedObject) -> str:
    words = obj.label or " ".join(
        w for w in (obj.colour.replace("_", " ") if obj.colour else "",
                    obj.category.replace("_", " ")) if w)
    if obj.name:
        words += f" ({obj.name})"
    if obj.distance is None:
        return f"{words} {side_words(obj.bearing)}"
    return f"{words} {obj.distance:.1f} m {side_words(obj.bearing)}"


def describe_view(view: ViewPerception) -> str:
    way = (f"walkable for {view.free_distance:.1f} m" if view.walkable
           else f"blocked at {view.free_distance:.1f} m")
    seen = "; ".join(describe_object(o) for o in view.objects[:8]) or "nothing notable"
    return f"{view.direction.label}: {way}; sees {seen}"
