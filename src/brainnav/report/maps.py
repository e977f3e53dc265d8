"""The episode map: the agent's dual map, its trajectory, poses and goals, over the scene.

Frames: a step's ``pose`` and its ``map`` are in the odometry frame anchored at the start pose;
``true_pose``, the goals and the scene layout are in the scene frame. When the header has a
``start_true_pose`` everything is drawn in the scene frame (odometry points are carried over
with :meth:`Pose.in_world`). Without it nothing ties the two frames together, so the drawing
stays in the odometry frame and leaves out the scene, the true poses and the goals.

Uses matplotlib's object API (no pyplot), like :mod:`brainnav.sim.topdown`.
"""

from __future__ import annotations

import textwrap
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Circle

from brainnav.errors import BrainNavError
from brainnav.sim.layout import Layout, resolve
from brainnav.sim.loader import load_scene
from brainnav.sim.topdown import draw_path, draw_pose, draw_scene, new_figure
from brainnav.types import Pose

MAP_NAME = "map.png"
EDGE_STYLES: dict[str, dict[str, Any]] = {
    "perception": {"color": "silver", "linestyle": "-", "linewidth": 1.0},
    "motion": {"color": "slategray", "linestyle": "-", "linewidth": 2.0},
    "blocked": {"color": "red", "linestyle": "--", "linewidth": 1.5},
}
TRAJECTORY_COLOUR = "royalblue"
TRUTH_COLOUR = "forestgreen"
START_COLOUR = "darkcyan"
FINAL_COLOUR = "purple"
GOAL_COLOUR = "magenta"
MIN_SPAN = 4.0  # metres shown at least along each axis
# robot names that mean hardware: their scene (if any) is not the world they drove in
REAL_ROBOTS = ("limo", "ros2", "real")

Point = tuple[float, float]


# ------------------------------------------------------------------------------ records
def header_of(records: list[dict[str, Any]]) -> dict[str, Any]:
    """The ``episode`` header record, or an empty dict when the log has none."""
    return next((r for r in records if r.get("type") == "episode"), {})


def step_records(records: list[dict[str, Any]]) -> list[dict[str, Any]]:
    return [r for r in records if r.get("type") == "step"]


def pose_of(value: Any) -> Pose | None:
    """A pose from a logged ``{x, y, heading}`` dict; None when absent or malformed."""
    if not isinstance(value, dict):
        return None
    try:
        return Pose(float(value["x"]), float(value["y"]), float(value.get("heading") or 0.0))
    except (KeyError, TypeError, ValueError):
        return None


def _robot_name(robot: Any) -> str:
    if isinstance(robot, dict):
        robot = robot.get("kind") or robot.get("name") or robot.get("type") or ""
    return str(robot or "").lower()


def is_real_robot(robot: Any) -> bool:
    return _robot_name(robot).startswith(REAL_ROBOTS)


def layout_for(records: list[dict[str, Any]]) -> Layout | None:
    """The scene the episode ran in, or None for a real robot, no scene or an unloadable one."""
    header = header_of(records)
    scene = header.get("scene")
    if not scene or is_real_robot(header.get("robot")):
        return None
    try:
        return resolve(load_scene(str(scene)))
    except (BrainNavError, OSError, ValueError, ImportError):
        return None


@dataclass(frozen=True, slots=True)
class Frame:
    """Carries odometry-frame poses into the drawing's frame (the scene's, when known)."""

    start: Pose | None  # the start pose in the scene frame

    @property
    def in_scene(self) -> bool:
        return self.start is not None

    def pose(self, odometry: Pose) -> Pose:
        return odometry.in_world(self.start) if self.start is not None else odometry

    def point(self, x: float, y: float) -> Point:
        pose = self.pose(Pose(x, y))
        return pose.x, pose.y


@dataclass(frozen=True, slots=True)
class Place:
    id: str
    x: float
    y: float
    visited: bool


def _place(item: Any) -> Place | None:
    """A logged place; None for one without a position (the topological-only map)."""
    try:
        if isinstance(item, dict):
            # the log names x and y; a MapState's PlaceInfo carries them as ``position``
            x, y = (item["x"], item["y"]) if "x" in item else item["position"]
            return Place(str(item["id"]), float(x), float(y), bool(item.get("visited", False)))
        if isinstance(item, list | tuple) and len(item) >= 3:
            visited = bool(item[4]) if len(item) > 4 else False
            return Place(str(item[0]), float(item[1]), float(item[2]), visited)
    except (KeyError, TypeError, ValueError):
        pass
    return None


def places_of(map_record: dict[str, Any]) -> list[Place]:
    places = (_place(item) for item in map_record.get("places") or [])
    return [p for p in places if p is not None]


def edges_of(map_record: dict[str, Any]) -> list[tuple[str, str, str]]:
    """Edges as (a, b, kind) with ids as text; a kind-less edge counts as a motion edge."""
    edges = []
    for item in map_record.get("edges") or []:
        if isinstance(item, dict):
            a, b = item.get("a", item.get("source")), item.get("b", item.get("target"))
            kind = item.get("kind", "motion")
        elif isinstance(item, list | tuple) and len(item) >= 2:
            a, b = item[0], item[1]
            kind = item[2] if len(item) > 2 else "motion"
        else:
            continue
        edges.append((str(a), str(b), str(kind)))
    return edges


def trajectory(steps: list[dict[str, Any]], key: str) -> list[Pose]:
    """The step poses under ``key`` plus where the last step's motion left the robot."""
    poses = [p for p in (pose_of(s.get(key)) for s in steps) if p is not None]
    if steps:
        # the last step's pose is before its motion; the motion results say where it ended
        motion = steps[-1].get("motion") or []
        last = pose_of(motion[-1].get(key)) if motion and isinstance(motion[-1], dict) else None
        if last is not None:
            poses.append(last)
    return poses


# ------------------------------------------------------------------------------ drawing
def _draw_edges(axes: Axes, places: dict[str, Place], edges: list[tuple[str, str, str]],
                frame: Frame) -> list[Point]:
    labelled: set[str] = set()
    points: list[Point] = []
    for a, b, kind in edges:
        if a not in places or b not in places:
            continue
        style = EDGE_STYLES.get(kind, EDGE_STYLES["perception"])
        label = f"{kind} edge" if kind not in labelled else "_nolegend_"
        labelled.add(kind)
        ends = [frame.point(places[a].x, places[a].y), frame.point(places[b].x, places[b].y)]
        xs, ys = zip(*ends, strict=True)
        axes.plot(xs, ys, label=label, zorder=4, **style)
        points += ends
    return points


def _draw_places(axes: Axes, places: list[Place], current: str | None,
                 frame: Frame) -> list[Point]:
    points = [frame.point(p.x, p.y) for p in places]
    for visited, style in ((True, {"c": "navy", "label": "visited place"}),
                           (False, {"facecolors": "white", "edgecolors": "darkorange",
                                    "label": "candidate place"})):
        chosen = [pt for pt, p in zip(points, places, strict=True) if p.visited == visited]
        if chosen:
            xs, ys = zip(*chosen, strict=True)
            axes.scatter(xs, ys, s=30, marker="o", linewidths=1.5, zorder=7, **style)
    for (x, y), place in zip(points, places, strict=True):
        axes.annotate(place.id, (x, y), xytext=(4, 4), textcoords="offset points", fontsize=7,
                      color="navy" if place.visited else "darkorange", zorder=8)
        if place.id == current:
            axes.scatter([x], [y], s=160, facecolors="none", edgecolors="black",
                         linewidths=1.2, zorder=7, label="current place")
    return points


def _draw_dual_map(axes: Axes, map_record: Any, frame: Frame) -> list[Point]:
    if not isinstance(map_record, dict):
        return []
    places = places_of(map_record)
    by_id = {p.id: p for p in places}
    current = map_record.get("current")
    points = _draw_edges(axes, by_id, edges_of(map_record), frame)
    return points + _draw_places(axes, places, None if current is None else str(current), frame)


def _draw_trajectories(axes: Axes, steps: list[dict[str, Any]], frame: Frame) -> list[Point]:
    odometry = [frame.pose(p) for p in trajectory(steps, "pose")]
    draw_path(axes, [(p.x, p.y) for p in odometry], TRAJECTORY_COLOUR, "trajectory (odometry)")
    points = [(p.x, p.y) for p in odometry]
    truth = trajectory(steps, "true_pose") if frame.in_scene else []
    if truth:
        draw_path(axes, [(p.x, p.y) for p in truth], TRUTH_COLOUR, "ground truth")
        draw_pose(axes, truth[-1], colour=TRUTH_COLOUR)
        points += [(p.x, p.y) for p in truth]
    # the odometry frame's origin is the start pose, whatever the log's first step says
    draw_pose(axes, frame.pose(Pose(0.0, 0.0)), colour=START_COLOUR)
    if odometry:
        draw_pose(axes, odometry[-1], colour=FINAL_COLOUR)
    return points


def _draw_goals(axes: Axes, goals: Iterable[Any]) -> list[Point]:
    points: list[Point] = []
    for goal in goals:
        if not isinstance(goal, dict) or goal.get("x") is None or goal.get("y") is None:
            continue
        x, y, radius = float(goal["x"]), float(goal["y"]), float(goal.get("radius") or 1.0)
        axes.add_patch(Circle((x, y), radius, facecolor=GOAL_COLOUR, alpha=0.12, zorder=3))
        axes.add_patch(Circle((x, y), radius, fill=False, edgecolor=GOAL_COLOUR, linewidth=1.5,
                              linestyle="--", zorder=3, label="_nolegend_" if points else "goal"))
        text = goal.get("label") or goal.get("kind") or "goal"
        axes.annotate(str(text), (x, y), fontsize=7, color=GOAL_COLOUR, ha="center",
                      va="center", zorder=8)
        points += [(x - radius, y - radius), (x + radius, y + radius)]
    return points


def _draw_movers(axes: Axes, steps: list[dict[str, Any]]) -> list[Point]:
    """Where walking persons and appeared obstacles were at the end (scene frame)."""
    movers = (steps[-1].get("dynamic") or {}) if steps else {}
    points: list[Point] = []
    for name, xy in movers.items():
        if not isinstance(xy, list | tuple) or len(xy) < 2:
            continue
        x, y = float(xy[0]), float(xy[1])
        axes.plot([x], [y], marker="X", markersize=10, color="darkorange", zorder=7,
                  label="_nolegend_" if points else "moving thing (at the end)")
        axes.annotate(str(name), (x, y), xytext=(6, 6), textcoords="offset points",
                      fontsize=7, color="darkorange", zorder=8)
        points.append((x, y))
    return points


def _legend(axes: Axes) -> None:
    handles, labels = axes.get_legend_handles_labels()
    # the pose arrows are patches without labels: stand-ins give them a legend entry
    for colour, text in ((START_COLOUR, "start pose"), (FINAL_COLOUR, "final pose")):
        handles.append(Line2D([], [], color=colour, marker=">", linestyle="none"))
        labels.append(text)
    axes.legend(handles, labels, fontsize=7, loc="best", framealpha=0.85)


def _fit(axes: Axes, points: list[Point], layout: Layout | None, margin: float = 0.5) -> None:
    """Limits that show the scene and everything drawn, whichever reaches further."""
    if layout is not None:
        xmin, ymin, xmax, ymax = layout.bounds
        points = [*points, (xmin, ymin), (xmax, ymax)]
    if not points:
        points = [(-1.0, -1.0), (1.0, 1.0)]
    xs, ys = zip(*points, strict=True)
    for low, high, set_limits in ((min(xs), max(xs), axes.set_xlim),
                                  (min(ys), max(ys), axes.set_ylim)):
        # a short run still gets a few metres of view, so the pose arrows keep their scale
        pad = max(margin, (MIN_SPAN - (high - low)) / 2)
        set_limits(low - pad, high + pad)
    axes.set_aspect("equal")


def _title(header: dict[str, Any], frame: Frame) -> str:
    instruction = str(header.get("instruction") or "(no instruction)")
    lines = textwrap.wrap(instruction, 90) or [instruction]
    where = f"scene frame ({header.get('scene')})" if frame.in_scene else "odometry frame"
    return "\n".join([*lines[:4], where])


def _new_axes(layout: Layout | None) -> tuple[Figure, Axes]:
    if layout is not None:
        return new_figure(layout)
    figure = Figure(figsize=(8.0, 8.0), dpi=100)
    FigureCanvasAgg(figure)
    return figure, figure.add_subplot(1, 1, 1)


def draw_episode_map(records: list[dict[str, Any]], out_path: Path,
                     layout: Layout | None = None) -> Path:
    """Draw the episode's map as a PNG; ``out_path`` is the file, or a folder for map.png."""
    out_path = Path(out_path)
    if out_path.is_dir():
        out_path = out_path / MAP_NAME
    header = header_of(records)
    steps = step_records(records)
    frame = Frame(pose_of(header.get("start_true_pose")))
    if not frame.in_scene:
        layout = None  # the scene frame cannot be related to the odometry frame
    figure, axes = _new_axes(layout)
    if layout is not None:
        draw_scene(axes, layout)
    points = _draw_dual_map(axes, steps[-1].get("map") if steps else None, frame)
    points += _draw_trajectories(axes, steps, frame)
    if frame.in_scene:
        points += _draw_goals(axes, header.get("goals") or [])
        points += _draw_movers(axes, steps)
    _fit(axes, points, layout)
    axes.set_xlabel("x (m)")
    axes.set_ylabel("y (m)")
    axes.grid(True, linewidth=0.3, alpha=0.5)
    axes.set_title(_title(header, frame), fontsize=9)
    _legend(axes)
    figure.tight_layout()
    figure.savefig(out_path)
    return out_path
