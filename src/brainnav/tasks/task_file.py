"""Task files: YAML or JSONL lists of tasks, validated with pydantic.

A YAML file holds a list of tasks (or ``{tasks: [...]}``); a JSONL file one task per line. A
file with no task in it (empty, or only comments) is an error, in either format.
Every error names the file, the line and the field::

    tasks.yaml:14: task 'lab-bin': goals.0.radius: Input should be greater than 0

A task (see ``docs/metrics.md`` for how each goal kind is judged)::

    - id: lab-bin                    # its episodes' folder name: letters, digits, - _ .
      scene: lab                     # built-in name, random:<seed> or a scene .yaml path
      #                                (a relative path is read from this file's folder)
      category: targeted-search      # one of brainnav.tasks.task.CATEGORIES
      instruction: Find a blue trash can.
      start: {x: 0.0, y: 0.2, heading: 0}    # optional, scene frame
      goals:                         # ordered; each one of object, category, point,
        - {object: trash-can, radius: 1.0}   #   between, person, motions; goals one after
        #                                      another with the same `group: N` may come in
        #                                      any order ("visit A and B, in any order")
      events:                        # optional: an obstacle on the way, a walking person
        - obstacle: {id: box-1, ahead: 1.0, trigger: {step: 2}}
        - person: {id: walker, waypoints: [[0, 3], [2, 3]], speed: 0.3}
      max_steps: 25
"""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path
from typing import Annotated, Any, Literal, get_args

import yaml
from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    ValidationError,
    field_validator,
    model_validator,
)

from brainnav.errors import ConfigError
from brainnav.scene.schema import DynamicObstacle, Person
from brainnav.tasks.task import CATEGORIES, Task, clean_instruction
from brainnav.types import MacroAction
from brainnav.userfiles import read_text_file, write_atomic

Category = Literal["targeted-search", "path", "multi-step", "avoidance", "multi-target",
                   "interaction", "relation", "negation", "return", "any-order"]
assert set(get_args(Category)) == set(CATEGORIES)

_GOAL_KINDS = ("object", "category", "point", "between", "person", "motions")


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class StartPose(_Strict):
    x: float
    y: float
    heading: float = 0.0


class GoalSpec(_Strict):
    """Exactly one of the kinds, and a success radius (metres)."""

    object: str | None = None
    category: str | None = None
    point: tuple[float, float] | None = None
    between: tuple[str, str] | None = None
    person: str | None = None
    motions: tuple[str, ...] | None = None
    radius: Annotated[float, Field(gt=0, le=10)] = 1.0
    #: goals with the same group number, one after another, may be reached in any order
    group: Annotated[int, Field(ge=1)] | None = None

    @model_validator(mode="after")
    def _one_kind(self) -> GoalSpec:
        given = [k for k in _GOAL_KINDS if getattr(self, k) is not None]
        if len(given) != 1:
            raise ValueError(f"give exactly one of {', '.join(_GOAL_KINDS)}; got "
                             f"{', '.join(given) or 'none'}")
        for motion in self.motions or ():
            MacroAction.parse(motion)  # a ValueError names the valid actions
        return self

    def to_dict(self) -> dict[str, Any]:
        return self.model_dump(exclude_none=True, mode="json")


class EventSpec(_Strict):
    """A dynamic event: an obstacle placed on the way, or a walking person (scene schema)."""

    obstacle: DynamicObstacle | None = None
    person: Person | None = None

    @model_validator(mode="after")
    def _one_kind(self) -> EventSpec:
        if (self.obstacle is None) == (self.person is None):
            raise ValueError("give exactly one of obstacle, person")
        return self


#: A task id names its episodes' folder: letters, digits, '-', '_' and '.', not first '.'.
TASK_ID = r"^[A-Za-z0-9_-][A-Za-z0-9_.-]{0,99}$"


class TaskSpec(_Strict):
    id: Annotated[str, Field(min_length=1, max_length=100, pattern=TASK_ID)]
    scene: Annotated[str, Field(min_length=1)]
    category: Category
    instruction: Annotated[str, Field(min_length=1)]
    start: StartPose | None = None
    goals: Annotated[tuple[GoalSpec, ...], Field(min_length=1)]
    events: tuple[EventSpec, ...] = ()
    max_steps: Annotated[int, Field(ge=1, le=1000)] = 25
    note: str = ""

    @field_validator("instruction")
    @classmethod
    def _clean(cls, text: str) -> str:
        cleaned = clean_instruction(text)
        if not cleaned:
            raise ValueError("the instruction is empty once control characters are removed")
        return cleaned

    def to_task(self, source: str = "") -> Task:
        start = (self.start.x, self.start.y, self.start.heading) if self.start else None
        return Task(self.id, self.scene, self.category, self.instruction,
                    tuple(g.to_dict() for g in self.goals), self.max_steps, self.note,
                    start=start,
                    events=tuple(e.model_dump(exclude_none=True, mode="json")
                                 for e in self.events),
                    source=source)


def task_to_dict(task: Task) -> dict[str, Any]:
    """A task as a task-file record (what :func:`load_tasks` reads back)."""
    data: dict[str, Any] = {"id": task.id, "scene": task.scene, "category": task.category,
                            "instruction": task.instruction, "goals": list(task.goals),
                            "max_steps": task.max_steps}
    if task.start is not None:
        data["start"] = dict(zip(("x", "y", "heading"), task.start, strict=True))
    if task.events:
        data["events"] = list(task.events)
    if task.note:
        data["note"] = task.note
    return data


# ------------------------------------------------------------------------------ reading
def _field(loc: tuple[int | str, ...]) -> str:
    return ".".join(str(part) for part in loc) or "(task)"


def _format(source: str, line: int, record: Any, error: ValidationError) -> str:
    name = record.get("id") if isinstance(record, dict) else None
    who = f"task {name!r}: " if name else ""
    errors = error.errors()
    # an invalid goal also makes its list too short: report the goal, not the list
    errors = [e for e in errors if not any(len(o["loc"]) > len(e["loc"])
                                           and o["loc"][:len(e["loc"])] == e["loc"]
                                           for o in errors)] or errors
    problems = "; ".join(f"{_field(e['loc'])}: {e['msg']}" for e in errors)
    return f"{source}:{line}: {who}{problems}"


def _line_in(node: yaml.Node | None, loc: tuple[int | str, ...]) -> int | None:
    """The 1-based line of the YAML node at ``loc`` (as deep as it exists)."""
    line = node.start_mark.line + 1 if node is not None else None
    for part in loc:
        if isinstance(node, yaml.SequenceNode) and isinstance(part, int) \
                and part < len(node.value):
            node = node.value[part]
        elif isinstance(node, yaml.MappingNode):
            match = next((v for k, v in node.value if k.value == str(part)), None)
            if match is None:
                break
            node = match
        else:
            break
        line = node.start_mark.line + 1
    return line


def _validate(record: Any, source: str, line: int, node: yaml.Node | None = None) -> Task:
    try:
        spec = TaskSpec.model_validate(record)
    except ValidationError as error:
        first = error.errors()[0]["loc"] if error.errors() else ()
        where = _line_in(node, tuple(first)) if node is not None else None
        raise ConfigError(_format(source, where or line, record, error)) from None
    return spec.to_task(f"{source}:{line}")


def _yaml_tasks(text: str, source: str) -> list[Task]:
    try:
        data = yaml.safe_load(text)
        root = yaml.compose(text)
    except yaml.YAMLError as error:
        mark = getattr(error, "problem_mark", None)
        line = f"{mark.line + 1}" if mark is not None else "?"
        raise ConfigError(f"{source}:{line}: not valid YAML: {error}") from None
    items_node = root
    if data is None:  # an empty file (or only comments): as an empty JSONL file
        return []
    if isinstance(data, dict) and "tasks" in data:
        data = data["tasks"]
        # a mapping parses from a mapping node (``root`` is None only for an empty document)
        items_node = (next((v for k, v in root.value if k.value == "tasks"), None)
                      if isinstance(root, yaml.MappingNode) else None)
    if not isinstance(data, list):
        raise ConfigError(f"{source}:1: a task file holds a list of tasks (or tasks: [...])")
    nodes = items_node.value if isinstance(items_node, yaml.SequenceNode) else [None] * len(data)
    return [_validate(record, source, node.start_mark.line + 1 if node else 0, node)
            for record, node in zip(data, nodes, strict=True)]


def _jsonl_tasks(text: str, source: str) -> list[Task]:
    tasks = []
    for number, line in enumerate(text.splitlines(), start=1):
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        try:
            record = json.loads(line)
        except json.JSONDecodeError as error:
            raise ConfigError(f"{source}:{number}: not valid JSON: {error.msg} "
                              f"(column {error.colno})") from None
        tasks.append(_validate(record, source, number))
    return tasks


def _scene_beside(task: Task, path: Path) -> Task:
    """A task whose scene is a relative path to a file: that path from the task file's
    folder, wherever brainnav runs from."""
    from brainnav.scene.loader import RANDOM_PREFIX, builtin_scenes

    scene = task.scene
    if scene.startswith(RANDOM_PREFIX) or scene in builtin_scenes():
        return task
    scene_path = Path(scene).expanduser()
    if scene_path.is_absolute():
        return task
    return replace(task, scene=str(path.parent / scene_path))


def load_tasks(path: str | Path) -> list[Task]:
    """Every task of a ``.yaml``/``.yml`` or ``.jsonl`` file; ids must be unique."""
    path = Path(path)
    text = read_text_file(path, "task file", "a .yaml or .jsonl file")
    if path.suffix in (".jsonl", ".json"):
        tasks = _jsonl_tasks(text, str(path))
    elif path.suffix in (".yaml", ".yml"):
        tasks = _yaml_tasks(text, str(path))
    else:
        raise ConfigError(f"{path}: a task file ends in .yaml, .yml or .jsonl")
    if not tasks:  # an empty YAML or JSONL file alike
        raise ConfigError(f"{path}: the task file holds no tasks")
    tasks = [_scene_beside(task, path) for task in tasks]
    seen: dict[str, str] = {}
    for task in tasks:
        if task.id in seen:
            raise ConfigError(f"{task.source}: duplicate task id {task.id!r} "
                              f"(first at {seen[task.id]})")
        seen[task.id] = task.source
    return tasks


def write_tasks(tasks: list[Task], path: str | Path) -> Path:
    """Write tasks as a task file (JSONL or YAML by the suffix)."""
    path = Path(path)
    records = [task_to_dict(t) for t in tasks]
    if path.suffix == ".jsonl":
        write_atomic(path, "".join(json.dumps(r) + "\n" for r in records))
    else:
        write_atomic(path, yaml.safe_dump(records, sort_keys=False))
    return path
