"""Per-episode metrics aggregated per (agent, category): what every report of an evaluation
is drawn from."""

from __future__ import annotations

from collections.abc import Sequence

from brainnav.eval.metrics import EpisodeMetrics, aggregate
from brainnav.tasks import CATEGORIES

Table = dict[tuple[str, str], dict[str, float]]


def tabulate(rows: Sequence[EpisodeMetrics], agents: Sequence[str]) -> Table:
    """Aggregates per (agent, category) and per (agent, "all")."""
    table: Table = {}
    for agent in agents:
        mine = [r for r in rows if r.agent == agent]
        table[(agent, "all")] = aggregate(mine)
        for category in CATEGORIES:
            table[(agent, category)] = aggregate([r for r in mine if r.category == category])
    return table
