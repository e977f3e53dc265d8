"""Top-down drawings of a scene: walls, labelled objects, areas, persons' routes, poses.

Uses matplotlib's object API (no pyplot), so it is safe in threads and headless processes.
Other drawings (the agent's maps, evaluation trajectories) draw on top of :func:`draw_scene`.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from pathlib import Path

from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.patches import FancyArrow, Polygon, Rectangle

from brainnav.sim.layout import Layout, PlacedObject
from brainnav.sim.library import COLOURS
from brainnav.types import Pose, heading_vector


def new_figure(layout: Layout, size: float = 8.0) -> tuple[Figure, Axes]:
    xmin, ymin, xmax, ymax = layout.bounds
    aspect = (ymax - ymin + 1) / max(xmax - xmin + 1, 1e-6)
    figure = Figure(figsize=(size, max(3.0, size * aspect)), dpi=100)
    FigureCanvasAgg(figure)
    axes = figure.add_subplot(1, 1, 1)
    return figure, axes


def draw_pose(axes: Axes, pose: Pose, colour: str = "crimson", label: str | None = None,
              length: float = 0.45) -> None:
    dx, dy = heading_vector(pose.heading)
    axes.add_patch(FancyArrow(pose.x, pose.y, dx * length, dy * length, width=0.08,
                              head_width=0.25, head_length=0.18, color=colour, zorder=6,
                              length_includes_head=True))
    if label:
        axes.annotate(label, (pose.x, pose.y), xytext=(-6, -14), textcoords="offset points",
                      fontsize=8, color=colour, zorder=7)


def _draw_object(axes: Axes, obj: PlacedObject, label: bool) -> None:
    rgba = COLOURS[obj.colour]
    face = (rgba[0], rgba[1], rgba[2], 0.55 if obj.solid else 0.3)
    axes.add_patch(Polygon(obj.footprint(), closed=True, facecolor=face, edgecolor="black",
                           linewidth=0.8, linestyle="-" if obj.solid else "--", zorder=3))
    if label:
        cx, cy = obj.footprint_centre()
        axes.annotate(obj.name or obj.id, (cx, cy), fontsize=7, ha="center", va="center",
                      zorder=5, bbox={"boxstyle": "round,pad=0.15", "fc": "white", "ec": "none",
                                      "alpha": 0.75})


def draw_scene(axes: Axes, layout: Layout, *, labels: bool = True,
               extra_objects: Iterable[PlacedObject] = ()) -> None:
    """Walls, areas, objects (labelled), persons' routes and the start pose."""
    for area in layout.spec.areas:
        axes.add_patch(Rectangle((area.x, area.y), area.width, area.depth, facecolor="none",
                                 edgecolor="steelblue", linestyle=":", linewidth=1, zorder=1))
        if labels:
            axes.annotate(area.name, (area.x + 0.1, area.y + area.depth - 0.1), fontsize=7,
                          color="steelblue", va="top", zorder=2)
    for wall in layout.walls:
        if wall.z_bottom > 0:  # a lintel over a doorway: the floor below is open
            continue
        axes.add_patch(Polygon(wall.corners(), closed=True, facecolor="dimgray",
                               edgecolor="black", linewidth=0.5, zorder=2))
    for obj in list(layout.objects) + list(extra_objects):
        _draw_object(axes, obj, labels)
    for person in layout.spec.persons:
        points = list(person.waypoints) + ([person.waypoints[0]] if person.loop else [])
        xs, ys = zip(*points, strict=True)
        axes.plot(xs, ys, linestyle="--", color="darkorange", linewidth=1, zorder=4)
        axes.annotate(person.name or person.id, points[0], fontsize=7, color="darkorange",
                      zorder=5)
    start = layout.spec.start
    draw_pose(axes, Pose(start.x, start.y, start.heading), label="start")
    xmin, ymin, xmax, ymax = layout.bounds
    axes.set_xlim(xmin - 0.5, xmax + 0.5)
    axes.set_ylim(ymin - 0.5, ymax + 0.5)
    axes.set_aspect("equal")
    axes.set_xlabel("x (m)")
    axes.set_ylabel("y (m)")
    axes.grid(True, linewidth=0.3, alpha=0.5)


def draw_path(axes: Axes, points: Sequence[tuple[float, float]], colour: str = "royalblue",
              label: str | None = None) -> None:
    if len(points) == 0:
        return
    xs, ys = zip(*points, strict=True)
    axes.plot(xs, ys, "-o", color=colour, markersize=3, linewidth=1.5, label=label, zorder=5)


def save_topdown(layout: Layout, path: str | Path, title: str | None = None) -> Path:
    """Write the scene's top-down drawing as a PNG."""
    figure, axes = new_figure(layout)
    draw_scene(axes, layout)
    axes.set_title(title or f"{layout.spec.name}: {layout.spec.description}"[:90], fontsize=10)
    figure.tight_layout()
    path = Path(path)
    figure.savefig(path)
    return path
