"""Built-in tasks: the paper's ten appendix instructions and its case study, with goals.

A task names a scene, an instruction, the paper's category and its goals, given as scene object
ids; :func:`resolve_goals` turns them into :class:`brainnav.tasks.goals.Goal` values in the scene
frame. A task may also move the start pose and add dynamic events (an obstacle placed on the
way, a walking person); :func:`scene_for_task` applies them to the scene's spec. Task files
and suites live in :mod:`brainnav.tasks.task_file` and :mod:`brainnav.tasks.suites`.
"""

from __future__ import annotations

import dataclasses
import re
import unicodedata
from dataclasses import dataclass
from typing import Any

import numpy as np

from brainnav.errors import ConfigError, UsageError, did_you_mean
from brainnav.geometry import rectangle_distance
from brainnav.scene.layout import Layout
from brainnav.scene.schema import DynamicObstacle, Person, SceneSpec, Start
from brainnav.tasks.goals import SIGHT_RANGE, Goal
from brainnav.types import MacroAction, Pose

#: Terminal escape sequences (CSI such as colours and cursor moves, OSC such as titles).
_ESCAPES = re.compile(r"\x1b\[[0-?]*[ -/]*[@-~]|\x1b\][^\x07\x1b]*(?:\x07|\x1b\\)?|\x1b.?")
_CONTROL: dict[int, str | None] = {c: None for c in (*range(0x20), *range(0x7f, 0xa0))}
_CONTROL.update({ord(c): " " for c in "\t\n\r\v\f"})


def clean_instruction(text: str) -> str:
    """The instruction without control characters (a newline or tab becomes a space; escape
    sequences, NULs and bidirectional overrides go), trimmed: what every brain reads."""
    cleaned = _ESCAPES.sub("", text).translate(_CONTROL)
    cleaned = "".join(c for c in cleaned if unicodedata.category(c) != "Cf")
    return cleaned.strip()


#: The paper's six categories: what ``generated``, ``val``, ``test`` and the protocol hold.
PAPER_CATEGORIES = ("targeted-search", "path", "multi-step", "avoidance", "multi-target",
                    "interaction")
#: Language as people say it (issue 23): a target told by a landmark ("the chair next to the
#: table"), by what it is not ("the chair that is not red"), and going back to the start.
#: Two places to visit in any order (issue 24: the shortest tour). Only the ``language``
#: suite generates them, so the paper's suites keep their tasks.
LANGUAGE_CATEGORIES = ("relation", "negation", "return", "any-order")
CATEGORIES = PAPER_CATEGORIES + LANGUAGE_CATEGORIES
#: Each category as the tables and the page name it (the paper's words for its six).
CATEGORY_NAMES = {"path": "Path Nav", "targeted-search": "Targeted Search Nav",
                  "multi-step": "Multi-step", "avoidance": "Avoidance",
                  "multi-target": "Multi-target", "interaction": "Interaction",
                  "relation": "Relation", "negation": "Negation", "return": "Return",
                  "any-order": "Any order"}


@dataclass(frozen=True, slots=True)
class Task:
    id: str
    scene: str
    category: str
    instruction: str
    goals: tuple[dict[str, Any], ...]  # {"object": id} | {"category": c} | {"between": [a, b]}
    #                                    | {"person": id} | {"motions": [...]} ; optional radius
    max_steps: int = 25
    note: str = ""
    #: (x, y, heading) in the scene frame, replacing the scene's start; None keeps it
    start: tuple[float, float, float] | None = None
    #: {"obstacle": DynamicObstacle fields} | {"person": Person fields}, added to the scene
    events: tuple[dict[str, Any], ...] = ()
    source: str = ""  # "file:line" of a task read from a task file, for error messages

    @property
    def changes_scene(self) -> bool:
        return self.start is not None or bool(self.events)


BUILTIN_TASKS: tuple[Task, ...] = (
    Task("paper-1", "lab", "targeted-search", "Find a blue trash can.",
         ({"object": "trash-can"},)),
    Task("paper-2", "lab", "targeted-search",
         "Walk toward the table where the flowerpot is placed.", ({"object": "table"},)),
    Task("paper-3", "lab", "path", "Walk to the cabinet on the left front side.",
         ({"object": "cabinet-left"},)),
    Task("paper-4", "lab", "path", "Move in between the box and the chair.",
         ({"between": ["box", "chair-box"]},)),
    Task("paper-5", "corridor", "multi-target",
         "Walk down the hallway to the blue trash bin, then look for a pot of green plants, "
         "and finally stop by the staircase.",
         ({"object": "trash-bin"}, {"object": "plant"}, {"object": "staircase"})),
    Task("paper-6", "lab", "multi-target",
         "First walk to the side of the window, then proceed to a chair.",
         ({"object": "window"}, {"category": "chair"})),
    Task("paper-7", "corridor", "multi-step",
         "Proceed along the corridor, pass by a room, then turn right and enter the "
         "laboratory's main door.", ({"object": "lab-main-door"},)),
    Task("paper-8", "open-area", "multi-step",
         "Follow these steps: move forward, move backward, turn left, turn right, and stop.",
         ({"motions": ["forward", "backward", "turn_left", "turn_right", "stop"]},)),
    Task("paper-9", "lab", "avoidance",
         "Turn left to avoid the obstacle in order to find the blue trash can.",
         ({"object": "trash-can"},), note="a box appears on the way after the first step"),
    Task("paper-10", "open-area", "interaction", "Find a person and follow them.",
         ({"person": "person"},), max_steps=30),
    Task("case-study", "lab", "multi-step",
         "First move to the intersection at the center of the lab, then turn right to a row "
         "of chairs, and finally go to the door.",
         ({"object": "intersection"}, {"object": "chair-row"}, {"object": "main-door"})),
)


def builtin_task(task_id: str) -> Task:
    for task in BUILTIN_TASKS:
        if task.id == task_id:
            return task
    ids = [t.id for t in BUILTIN_TASKS]
    raise UsageError(f"unknown task {task_id!r}{did_you_mean(task_id, ids)}; built-in tasks: "
                     f"{', '.join(t.id for t in BUILTIN_TASKS)}")


def _normalise(text: str) -> str:
    return " ".join(text.lower().replace(",", " ").rstrip(" .!?").split())


def match_task(instruction: str, scene: str) -> Task | None:
    """The built-in task with this instruction (case, spaces, end punctuation aside) and scene."""
    wanted = _normalise(instruction)
    return next((t for t in BUILTIN_TASKS
                 if t.scene == scene and _normalise(t.instruction) == wanted), None)


def _footprint(layout: Layout, object_id: str, task: str) -> tuple[tuple[float, float], ...]:
    try:
        obj = layout.object(object_id)
    except KeyError:
        raise ConfigError(f"task {task}: scene {layout.spec.name!r} has no object "
                          f"{object_id!r}") from None
    return tuple((float(x), float(y)) for x, y in obj.footprint())


def _walls_near(layout: Layout, footprints: tuple[tuple[tuple[float, float], ...], ...]
                ) -> tuple[tuple[tuple[float, float], ...], ...]:
    """The wall pieces within SIGHT_RANGE of any footprint: what can hide the object from a
    point near enough to count (kept in the goal, so the judge needs no scene)."""
    near = []
    for wall in layout.walls:
        corners = wall.corners()
        # two rectangles' gap: the nearer of either's corners to the other
        if any(min(float(rectangle_distance(corners, np.array(f)).min()),
                   float(rectangle_distance(np.array(f), corners).min())) <= SIGHT_RANGE
               for f in footprints):
            near.append(tuple((round(float(x), 4), round(float(y), 4)) for x, y in corners))
    return tuple(near)


def resolve_goal(spec: dict[str, Any], layout: Layout, task: str,
                 start: tuple[float, float, float]) -> Goal:
    radius = float(spec.get("radius", 1.0))
    if "object" in spec:
        footprint = _footprint(layout, spec["object"], task)
        obj = layout.object(spec["object"])
        cx, cy = np.mean(footprint, axis=0)
        return Goal("object", obj.name or obj.describe(), float(cx), float(cy), radius,
                    obj.id, (footprint,), walls=_walls_near(layout, (footprint,)))
    if "category" in spec:
        objects = layout.find(category=spec["category"])
        if not objects:
            raise ConfigError(f"task {task}: scene {layout.spec.name!r} has no "
                              f"{spec['category']}")
        footprints = tuple(_footprint(layout, o.id, task) for o in objects)
        cx, cy = np.mean([np.mean(f, axis=0) for f in footprints], axis=0)
        return Goal("object", f"any {spec['category']}", float(cx), float(cy), radius, None,
                    footprints, walls=_walls_near(layout, footprints))
    if "between" in spec:
        a, b = (np.mean(_footprint(layout, i, task), axis=0) for i in spec["between"])
        mid = (a + b) / 2
        return Goal("point", f"between {spec['between'][0]} and {spec['between'][1]}",
                    float(mid[0]), float(mid[1]), radius)
    if "person" in spec:
        person = next((p for p in layout.spec.persons if p.id == spec["person"]), None)
        if person is None:
            raise ConfigError(f"task {task}: scene {layout.spec.name!r} has no person "
                              f"{spec['person']!r}")
        x, y = person.waypoints[0]
        return Goal("person", person.name or person.id, x, y, radius, person.id)
    if "point" in spec:
        x, y = (float(v) for v in spec["point"])
        return Goal("point", spec.get("label") or f"the point ({x:.2f}, {y:.2f})", x, y, radius)
    if "motions" in spec:
        # the paper's "forward, backward, turn left, turn right, stop" ends where it began;
        # any other sequence ends where its moves lead from the start pose
        end = motions_end(Pose(*start), spec["motions"], float(spec.get("step_length", 0.5)))
        return Goal("motions", "the commanded motions", end.x, end.y, radius,
                    actions=tuple(spec["motions"]))
    raise ConfigError(f"task {task}: a goal needs one of object, category, between, point, "
                      f"person, motions; got {sorted(spec)}")


def motions_end(start: Pose, motions: list[str] | tuple[str, ...], step_length: float = 0.5
                ) -> Pose:
    """Where literal macro actions lead from ``start`` if nothing blocks them."""
    pose = start
    for name in motions:
        action = MacroAction.parse(name)
        pose = pose.moved(action.translation * step_length, action.turn)
    return pose


def resolve_goals(task: Task, layout: Layout) -> tuple[Goal, ...]:
    start = layout.spec.start
    pose = (start.x, start.y, start.heading)
    # "group": n marks the goals an instruction lets come in any order (Goal.group)
    return tuple(dataclasses.replace(resolve_goal(spec, layout, task.id, pose),
                                     group=int(spec.get("group", 0))) for spec in task.goals)


def scene_for_task(task: Task, spec: SceneSpec) -> SceneSpec:
    """The scene's spec with the task's start pose and events applied (a validated copy)."""
    if not task.changes_scene:
        return spec
    update: dict[str, Any] = {}
    if task.start is not None:
        x, y, heading = task.start
        update["start"] = Start(x=x, y=y, heading=heading)
    obstacles = [DynamicObstacle.model_validate(e["obstacle"]) for e in task.events
                 if "obstacle" in e]
    persons = [Person.model_validate(e["person"]) for e in task.events if "person" in e]
    if obstacles:
        update["dynamic_obstacles"] = (*spec.dynamic_obstacles, *obstacles)
    if persons:
        update["persons"] = (*spec.persons, *persons)
    # model_copy skips validation: validate again so duplicate ids (and a start pose inside
    # a wall or an object) are caught here
    from brainnav.scene.loader import parse_scene

    return parse_scene(spec.model_copy(update=update).model_dump(),
                       f"scene {spec.name!r} with the task's changes")
