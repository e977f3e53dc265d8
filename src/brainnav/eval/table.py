"""Per-episode metrics aggregated per (agent, category): what every report of an evaluation
is drawn from, with bootstrap intervals for the paper's four figures."""

from __future__ import annotations

from collections.abc import Callable, Sequence

from brainnav.eval.metrics import EpisodeMetrics, aggregate
from brainnav.eval.stats import bootstrap_interval
from brainnav.tasks import CATEGORIES

Table = dict[tuple[str, str], dict[str, float]]
#: (agent, category) -> metric -> (low, high) of its 95 % interval; a metric is missing
#: where the cell has fewer than two episodes.
Intervals = dict[tuple[str, str], dict[str, tuple[float, float]]]

#: The per-episode value each aggregated figure is the mean of (as aggregate() scales it).
PER_EPISODE: dict[str, Callable[[EpisodeMetrics], float]] = {
    "SR": lambda r: 100.0 * r.success,
    "SPL": lambda r: 100.0 * r.spl,
    "NE": lambda r: r.navigation_error,
    "TL_steps": lambda r: float(r.steps),
}


def _cells(rows: Sequence[EpisodeMetrics], agents: Sequence[str]
           ) -> dict[tuple[str, str], list[EpisodeMetrics]]:
    cells = {}
    for agent in agents:
        mine = [r for r in rows if r.agent == agent]
        cells[(agent, "all")] = mine
        for category in CATEGORIES:
            cells[(agent, category)] = [r for r in mine if r.category == category]
    return cells


def tabulate(rows: Sequence[EpisodeMetrics], agents: Sequence[str]) -> Table:
    """Aggregates per (agent, category) and per (agent, "all")."""
    return {key: aggregate(cell) for key, cell in _cells(rows, agents).items()}


def intervals(rows: Sequence[EpisodeMetrics], agents: Sequence[str]) -> Intervals:
    """95 % bootstrap intervals over the episodes of each cell (errored ones left out, as
    in the means) for SR, SPL, NE and TL in steps."""
    found: Intervals = {}
    for key, cell in _cells(rows, agents).items():
        counted = [r for r in cell if not r.errored]
        found[key] = {}
        for metric, value in PER_EPISODE.items():
            interval = bootstrap_interval([value(r) for r in counted])
            if interval is not None:
                found[key][metric] = interval
    return found


__all__ = ["PER_EPISODE", "Intervals", "Table", "intervals", "tabulate"]
