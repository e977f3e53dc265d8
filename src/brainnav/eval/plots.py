"""Evaluation plots (matplotlib object API, no pyplot state): SR and SPL per category and
agent, and each task's trajectories drawn on its map."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from brainnav.eval.agents import label
from brainnav.eval.episode import load_episode
from brainnav.eval.metrics import EpisodeMetrics
from brainnav.eval.table import Table
from brainnav.tasks import CATEGORIES


def plot_rates(table: Table, agents: Sequence[str], path: Path) -> Path:
    figure = Figure(figsize=(11, 6.5), dpi=100)
    FigureCanvasAgg(figure)
    width = 0.8 / max(len(agents), 1)
    x = np.arange(len(CATEGORIES))
    for row, key in enumerate(("SR", "SPL")):
        axes = figure.add_subplot(2, 1, row + 1)
        for i, agent in enumerate(agents):
            values = [table[(agent, c)].get(key, np.nan) if table[(agent, c)].get("episodes")
                      else np.nan for c in CATEGORIES]
            axes.bar(x + (i - (len(agents) - 1) / 2) * width, values, width,
                     label=label(agent))
        axes.set_ylabel(f"{key} (%)")
        axes.set_ylim(0, 105)
        axes.set_xticks(x, CATEGORIES)
        axes.grid(axis="y", alpha=0.3)
    figure.axes[0].legend(fontsize=7, ncol=min(len(agents), 4), loc="upper right")
    figure.suptitle("Success rate and SPL per category and agent")
    figure.tight_layout()
    figure.savefig(path)
    return path


def plot_trajectories(rows: Sequence[EpisodeMetrics], agents: Sequence[str], folder: Path
                      ) -> list[Path]:
    """One PNG per task: its scene from above, the goals, every agent's trajectories."""
    from brainnav.sim.topdown import draw_scene

    folder.mkdir(parents=True, exist_ok=True)
    written = []
    colours = {a: f"C{i % 10}" for i, a in enumerate(agents)}
    for task in sorted({r.task for r in rows if r.task}):
        mine = [r for r in rows if r.task == task]
        record = load_episode(mine[0].run_dir)
        layout = record.layout()
        if layout is None:
            continue
        figure = Figure(figsize=(7, 7), dpi=90)
        FigureCanvasAgg(figure)
        axes = figure.add_subplot(1, 1, 1)
        draw_scene(axes, layout, labels=False)
        for goal in record.goals():
            axes.plot(goal.x, goal.y, marker="*", markersize=16, color="gold",
                      markeredgecolor="black")
        seen: set[str] = set()
        for row in mine:
            points = load_episode(row.run_dir).points()
            if len(points):
                axes.plot(points[:, 0], points[:, 1], color=colours.get(row.agent, "grey"),
                          alpha=0.6, linewidth=1.5,
                          label=label(row.agent) if row.agent not in seen else None)
                seen.add(row.agent)
        axes.legend(fontsize=7, loc="best")
        instruction = record.episode.header.instruction if record.episode else ""
        axes.set_title(f"{task}\n{instruction}"[:120], fontsize=8)
        path = folder / f"{task}.png"
        figure.savefig(path)
        written.append(path)
    return written
