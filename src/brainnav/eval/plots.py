"""Evaluation plots (matplotlib object API, no pyplot state), sized to be read at page width:
SR and SPL per category and agent with their 95 % intervals, SR and SPL against the
hallucination level when the results hold several, and each task's trajectories on its map
with start, goals, where each episode ended, and a legend."""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from brainnav.eval.agents import label
from brainnav.eval.episode_scores import load_episode
from brainnav.eval.metrics import EpisodeMetrics
from brainnav.eval.stats import bootstrap_interval
from brainnav.eval.table import Intervals, Table
from brainnav.tasks.goals import Goal
from brainnav.tasks.task import CATEGORIES, CATEGORY_NAMES
from brainnav.userfiles import save_atomic

#: Pixels across of the page-wide plots (shown at up to this width, never enlarged).
PAGE_WIDTH_PX = 1400
_DPI = 140
_NAMES = {**CATEGORY_NAMES, "path": "Path", "targeted-search": "Targeted search",
          "all": "All tasks"}


def _figure(width_px: int, height_px: int) -> Figure:
    figure = Figure(figsize=(width_px / _DPI, height_px / _DPI), dpi=_DPI)
    FigureCanvasAgg(figure)
    return figure


def _colours(agents: Sequence[str]) -> dict[str, str]:
    return {a: f"C{i % 10}" for i, a in enumerate(agents)}


def plot_rates(table: Table, agents: Sequence[str], path: Path,
               spread: Intervals | None = None) -> Path:
    """SR and SPL side by side, one group of bars per category that has episodes (and all
    tasks), one bar per agent, whiskers for the 95 % interval, the value on each bar."""
    order = sorted(CATEGORIES, key=lambda c: list(_NAMES).index(c) if c in _NAMES else 99)
    used = [c for c in order if any(table[(a, c)].get("episodes") for a in agents)]
    groups = [*used, "all"] if len(used) > 1 else used or ["all"]
    figure = _figure(PAGE_WIDTH_PX, 560)
    width = 0.8 / max(len(agents), 1)
    x = np.arange(len(groups))
    colours = _colours(agents)
    for column, key in enumerate(("SR", "SPL")):
        axes = figure.add_subplot(1, 2, column + 1)
        for i, agent in enumerate(agents):
            cells = [table[(agent, g)] for g in groups]
            values = [c.get(key, math.nan) if c.get("episodes") else math.nan for c in cells]
            lows, highs = [], []
            for g, v in zip(groups, values, strict=True):
                low, high = (spread or {}).get((agent, g), {}).get(key, (v, v))
                lows.append(max(v - low, 0.0) if math.isfinite(v) else 0.0)
                highs.append(max(high - v, 0.0) if math.isfinite(v) else 0.0)
            where = x + (i - (len(agents) - 1) / 2) * width
            bars = axes.bar(where, values, width * 0.92, color=colours[agent],
                            label=label(agent), yerr=[lows, highs], capsize=3,
                            error_kw={"elinewidth": 0.8, "ecolor": "#333"})
            axes.bar_label(bars, labels=[f"{v:.0f}" if math.isfinite(v) else ""
                                         for v in values], fontsize=7, padding=2)
        axes.set_title(f"{key} (%) per category", fontsize=10)
        axes.set_ylim(0, 112)
        axes.set_xticks(x, [_NAMES[g] for g in groups], fontsize=8,
                        rotation=20 if len(groups) > 4 else 0)
        axes.tick_params(axis="y", labelsize=8)
        axes.grid(axis="y", alpha=0.3)
        axes.spines[["top", "right"]].set_visible(False)
    figure.legend(*figure.axes[0].get_legend_handles_labels(), loc="upper center",
                  ncol=min(len(agents), 6), fontsize=8, frameon=False)
    figure.text(0.5, 0.01, "whiskers: 95 % bootstrap interval over episodes (cells with two "
                "or more episodes)", ha="center", fontsize=7, color="#555")
    figure.tight_layout(rect=(0, 0.04, 1, 0.92))
    save_atomic(path, figure.savefig)
    return path


def levels(rows: Sequence[EpisodeMetrics]) -> list[float]:
    """The hallucination levels the results hold (a sweep has two or more)."""
    return sorted({r.hallucination for r in rows if r.counted})


def plot_hallucination(rows: Sequence[EpisodeMetrics], agents: Sequence[str], path: Path
                       ) -> Path | None:
    """SR and SPL against the perception noise level, per agent, with 95 % bands; None
    when the results hold a single level."""
    found = levels(rows)
    if len(found) < 2:
        return None
    figure = _figure(PAGE_WIDTH_PX, 520)
    colours = _colours(agents)
    for column, (key, value) in enumerate((("SR", lambda r: 100.0 * r.success),
                                           ("SPL", lambda r: 100.0 * r.spl))):
        axes = figure.add_subplot(1, 2, column + 1)
        for agent in agents:
            means, lows, highs = [], [], []
            for level in found:
                cell = [value(r) for r in rows if r.agent == agent and r.counted
                        and r.hallucination == level]
                mean = float(np.mean(cell)) if cell else math.nan
                low, high = bootstrap_interval(cell) or (mean, mean)
                means.append(mean)
                lows.append(low)
                highs.append(high)
            axes.plot(found, means, marker="o", color=colours[agent], label=label(agent))
            axes.fill_between(found, lows, highs, color=colours[agent], alpha=0.15)
        axes.set_xticks(found, [f"{v:g}" for v in found])
        axes.set_title(f"{key} (%) against hallucination level", fontsize=10)
        axes.set_xlabel("hallucination level (perception noise)", fontsize=8)
        axes.set_ylim(0, 105)
        axes.grid(alpha=0.3)
        axes.tick_params(labelsize=8)
    figure.legend(*figure.axes[0].get_legend_handles_labels(), loc="upper center",
                  ncol=min(len(agents), 6), fontsize=8, frameon=False)
    figure.text(0.5, 0.01, "line: the mean over the level's episodes; band: its 95 % "
                "bootstrap interval (every level runs the same tasks, trials and seeds)",
                ha="center", fontsize=7, color="#555")
    figure.tight_layout(rect=(0, 0.04, 1, 0.92))
    save_atomic(path, figure.savefig)
    return path


def goal_points(goal: Goal) -> list[tuple[float, float]]:
    """Where to mark a goal: at each object it may be ("any chair": every chair), else its
    point."""
    if goal.footprints:
        return [(float(np.mean([p[0] for p in f])), float(np.mean([p[1] for p in f])))
                for f in goal.footprints if f]
    return [(goal.x, goal.y)]


def _legend_handles(agents: Sequence[str], colours: dict[str, str]) -> list[Line2D]:
    return [
        *(Line2D([], [], color=colours[a], linewidth=2, label=label(a)) for a in agents),
        Line2D([], [], marker="^", color="crimson", linestyle="", markersize=8,
               label="start (arrow: heading)"),
        Line2D([], [], marker="*", color="gold", markeredgecolor="black", linestyle="",
               markersize=13, label="goal"),
        Line2D([], [], marker="o", color="grey", markeredgecolor="black", linestyle="",
               markersize=7, label="end: success"),
        Line2D([], [], marker="X", color="grey", markeredgecolor="black", linestyle="",
               markersize=8, label="end: failure"),
    ]


def plot_trajectories(rows: Sequence[EpisodeMetrics], agents: Sequence[str], folder: Path
                      ) -> list[Path]:
    """One PNG per task: its scene from above with object labels, the goals, every agent's
    trajectories with where each ended, and a legend beside the map."""
    from brainnav.scene.drawing import draw_scene, drawable

    folder.mkdir(parents=True, exist_ok=True)
    written = []
    colours = _colours(agents)
    for task in sorted({r.task for r in rows if r.task}):
        mine = [r for r in rows if r.task == task and r.counted] or \
            [r for r in rows if r.task == task]
        record = load_episode(mine[0].run_dir)
        layout = record.layout()
        if layout is None:
            continue
        figure = _figure(1000, 680)
        axes = figure.add_axes((0.07, 0.09, 0.62, 0.83))
        draw_scene(axes, layout, labels=True)
        for goal in record.goals():
            for gx, gy in goal_points(goal):
                axes.plot(gx, gy, marker="*", markersize=15, color="gold",
                          markeredgecolor="black", zorder=8)
        for row in mine:
            points = load_episode(row.run_dir).points()
            if not len(points):
                continue
            colour = colours.get(row.agent, "grey")
            axes.plot(points[:, 0], points[:, 1], color=colour, alpha=0.75, linewidth=1.6,
                      zorder=6)
            axes.plot(points[-1, 0], points[-1, 1], marker="o" if row.success else "X",
                      markersize=8, color=colour, markeredgecolor="black", zorder=9)
        instruction = record.episode.header.instruction if record.episode else ""
        axes.set_title(task, fontsize=10, loc="left")
        figure.legend(handles=_legend_handles([a for a in agents
                                               if any(r.agent == a for r in mine)], colours),
                      loc="upper left", bbox_to_anchor=(0.72, 0.94), fontsize=8,
                      frameon=False)
        figure.text(0.72, 0.12, _wrap(f"“{drawable(instruction)}”", 30), fontsize=8, va="bottom",
                    style="italic", color="#333")
        path = folder / f"{task}.png"
        save_atomic(path, figure.savefig)
        written.append(path)
    return written


def _wrap(text: str, width: int) -> str:
    import textwrap

    return "\n".join(textwrap.wrap(text, width)[:8])


__all__ = ["PAGE_WIDTH_PX", "goal_points", "levels", "plot_hallucination", "plot_rates",
           "plot_trajectories"]
