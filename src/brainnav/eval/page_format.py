"""How the evaluation page writes a figure: shared by the page and its tables."""

from __future__ import annotations

import math

from brainnav.tasks.task import CATEGORY_NAMES

NAMES = {**CATEGORY_NAMES, "all": "All tasks"}


def fmt(value: float | None, digits: int = 2) -> str:
    """A figure, or an en dash where there is none (an errored episode records no SPL)."""
    if value is None or not math.isfinite(value):
        return "–"
    return f"{value:.{digits}f}"


def ci_span(interval: tuple[float, float] | None, digits: int) -> str:
    """An interval in small grey type beneath its figure, one digit rougher."""
    if interval is None:
        return ""
    rough = max(digits - 1, 0)
    return f'<span class="ci">[{fmt(interval[0], rough)}, {fmt(interval[1], rough)}]</span>'


__all__ = ["NAMES", "ci_span", "fmt"]
