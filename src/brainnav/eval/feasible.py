"""Whether a generated task can be finished: the feasibility check every generator of the
paper-protocol and ablation suites passes its tasks through.

The oracle's lattice module gives ``oracle_can_finish(task, layout) -> bool`` (the oracle
plans on the agent's own action lattice over the true occupancy, obstacles the task's events
drop included, within the step budget). Until that module is present this falls back to plain
reachability: every goal reachable in order on the occupancy grid with the task's fixed-place
obstacles already standing (an obstacle dropped ``ahead`` of the robot has no place before the
episode, so the fallback cannot foresee it).
"""

from __future__ import annotations

import importlib
import math
from collections.abc import Callable
from dataclasses import replace

from brainnav.errors import ConfigError, SceneError
from brainnav.sim.layout import Layout, PlacedObject, place_object, resolve
from brainnav.sim.loader import load_scene
from brainnav.sim.schema import SceneObject, SceneSpec
from brainnav.tasks import Task, resolve_goals, scene_for_task
from brainnav.types import Pose

#: Where the oracle branch may put its lattice module; the first that has the check wins.
_LATTICE_MODULES = ("brainnav.eval.lattice", "brainnav.baselines.lattice")
Check = Callable[[Task, Layout], bool]


def _oracle_check() -> Check | None:
    for name in _LATTICE_MODULES:
        try:
            module = importlib.import_module(name)
        except ImportError:
            continue
        check = getattr(module, "oracle_can_finish", None)
        if callable(check):
            return check
    return None


def task_layout(task: Task, base: SceneSpec | None = None) -> Layout:
    """The task's scene (``base`` when given: a spec already loaded) with its start and
    events applied."""
    return resolve(scene_for_task(task, base if base is not None else load_scene(task.scene)))


def with_obstacles(layout: Layout) -> Layout:
    """The layout with every fixed-place obstacle of its spec standing as a static object
    (what the occupancy grid of :mod:`brainnav.sim.geometry` then blocks)."""
    placed: list[PlacedObject] = []
    for index, obstacle in enumerate(layout.spec.dynamic_obstacles):
        if obstacle.x is None or obstacle.y is None:
            continue
        placed.append(place_object(SceneObject(
            id=obstacle.id, category=obstacle.category, colour=obstacle.colour,
            size=obstacle.size, x=obstacle.x, y=obstacle.y, heading=obstacle.heading),
            len(layout.objects) + index))
    return replace(layout, objects=(*layout.objects, *placed)) if placed else layout


def length_with_events(task: Task, layout: Layout) -> float:
    """The shortest length through every goal in order from the start, the task's fixed
    obstacles standing; ``inf`` when a goal is out of reach."""
    from brainnav.eval.reference import reference_path

    blocked = with_obstacles(layout)
    try:
        goals = resolve_goals(task, blocked)
    except ConfigError:
        return math.inf
    start = blocked.spec.start
    return reference_path(blocked, Pose(start.x, start.y, start.heading), goals).length


def reachable_with_events(task: Task, layout: Layout) -> bool:
    """Every goal reachable in order from the start, the task's fixed obstacles standing."""
    return math.isfinite(length_with_events(task, layout))


def can_finish(task: Task, layout: Layout | None = None) -> bool:
    """The oracle's verdict on the task when its check is available, else reachability."""
    try:
        layout = layout if layout is not None else task_layout(task)
    except (ConfigError, SceneError, ValueError):
        return False
    check = _oracle_check()
    return check(task, layout) if check is not None else reachable_with_events(task, layout)


def checker_name() -> str:
    """Which check :func:`can_finish` uses now (for the suite's notes)."""
    return "oracle_can_finish" if _oracle_check() is not None else "reachability"
