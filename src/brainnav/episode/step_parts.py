"""The pieces a step record is made of: poses, perception, the map's changes, the decision,
motion results and model calls. All are frozen pydantic models; see docs/agent.md.

Positions are metres, headings degrees (0 = the robot's initial facing, clockwise positive).
Non-finite floats are written as the strings "Infinity", "-Infinity" and "NaN".
"""

from __future__ import annotations

from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, field_validator

from brainnav.tasks.goals import Goal
from brainnav.types import ActionKind, Direction, MacroAction, Pose

Point = tuple[float, float]


class Record(BaseModel):
    """Base of every record: frozen, no unknown fields, infinities kept as strings."""

    model_config = ConfigDict(extra="forbid", frozen=True, ser_json_inf_nan="strings",
                              from_attributes=True)


class PoseRecord(Record):
    x: float
    y: float
    heading: float = 0.0

    def to_pose(self) -> Pose:
        return Pose(self.x, self.y, self.heading)


# ----------------------------------------------------------------------- perception
class FootprintRecord(Record):
    """The floor a perceived object covers (facing from the view's centre) and its heights."""

    width: float
    depth: float
    facing: float = 0.0
    base: float = 0.0
    height: float = 0.0


class ObjectRecord(Record):
    """One object a perceiver reported in a view."""

    category: str
    colour: str | None = None
    name: str | None = None
    distance: float | None = None  # None when the perceiver cannot tell
    bearing: float = 0.0  # degrees from the view's centre, clockwise positive
    label: str = ""
    footprint: FootprintRecord | None = None  # where the perceiver tells it


class ViewRecord(Record):
    """What the perceiver made of one view."""

    direction: Direction  # 0-3 = front, right, back, left
    heading: float
    objects: tuple[ObjectRecord, ...] = ()
    walkable: bool
    free_distance: float
    description: str = ""
    sight: tuple[tuple[float, float], ...] = ()  # (bearing, metres seen clear) across the view


# ------------------------------------------------------------------------------- map
class CandidateRecord(Record):
    """A place one step away along a view."""

    direction: Direction
    place: int
    heading: float
    walkable: bool
    free_distance: float
    visited: bool
    position: Point | None = None


class PlaceRecord(Record):
    id: int
    position: Point | None = None  # None on the topological-only map
    visited: bool = False


class EdgeRecord(Record):
    a: int
    b: int
    kind: str  # perception | motion | blocked

    @field_validator("kind", mode="before")
    @classmethod
    def _enum_value(cls, value: Any) -> Any:
        return getattr(value, "value", value)  # an EdgeKind enum member -> its string


class _MapFields(Record):
    """What a map record holds, whether it lists changes or the whole map."""

    current: int
    heading: float
    pose: PoseRecord
    candidates: tuple[CandidateRecord, ...] = ()
    places: tuple[PlaceRecord, ...] = ()
    edges: tuple[EdgeRecord, ...] = ()
    has_coordinates: bool = True
    has_topology: bool = True


class MapChange(_MapFields):
    """The map at a step as changes since the previous step's.

    ``places`` and ``edges`` hold the places and connections added or changed since the
    previous step (all of them when ``reset``: the map was rebuilt from nothing, as the
    ``--without mapping`` ablation does every step). The rest is the map's current state."""

    reset: bool = False


class MapSnapshot(_MapFields):
    """The whole map as it was at one step, rebuilt from the changes (see Episode.map_at)."""

    step: int


# ------------------------------------------------------------------------- decision
class ActionRecord(Record):
    kind: ActionKind
    place: int | None = None
    path: tuple[int, ...] = ()

    def describe(self) -> str:
        text = self.kind.value
        if self.place is not None:
            text += f" to place {self.place}"
        if self.path:
            text += f" via {list(self.path)}"
        return text


class DecisionRecord(Record):
    thought: str
    plan: tuple[str, ...] = ()
    action: ActionRecord
    commands: tuple[MacroAction, ...] = ()
    subgoal_index: int = 0


class Nav2Record(Record):
    """The Nav2 NavigateToPose goal that carried out one macro action (``--motion nav2``):
    its final status, the goal pose and the last feedback (see docs/robots.md)."""

    status: str  # succeeded | aborted | canceled | rejected | no server
    frame: str  # odom | map
    goal: tuple[float, float, float]  # x, y (m), yaw (rad, CCW) in ``frame`` (REP 103)
    distance_remaining: float | None = None  # metres, last feedback
    recoveries: int = 0  # number_of_recoveries, last feedback
    navigation_time: float = 0.0  # seconds, last feedback
    feedback: int = 0  # feedback messages received
    error_code: int = 0
    error_msg: str = ""
    cancel_reason: str = ""  # why BrainNav cancelled it (Ctrl-C, a safety stop); "" if not


class MotionRecord(Record):
    """One macro action carried out: odometry after it and, where known, the truth."""

    action: MacroAction
    pose: PoseRecord
    collided: bool = False
    obstacle: str | None = None
    distance_moved: float = 0.0
    angle_turned: float = 0.0
    duration: float = 0.0
    true_pose: PoseRecord | None = None
    nav2: Nav2Record | None = None  # None: driven by BrainNav's own closed loop


# ------------------------------------------------------------------------ model calls
class ImageInfo(Record):
    """An image sent to a model: the caller's name for it and its size."""

    label: str
    width: int = 0
    height: int = 0
    bytes: int = 0


class ModelCall(Record):
    """One logical model call: what was sent, what came back, and what it cost."""

    purpose: str  # perception, perception:front, decision, mapgpt, check
    model: str
    source: Literal["server", "replay", "cache"] = "server"
    requests: int = 0  # HTTP requests sent (retries and format fallbacks included)
    replies: int = 0  # replies read (1 + repairs asked)
    prompt_tokens: int = 0
    completion_tokens: int = 0
    latency_s: float = 0.0
    cost_usd: float | None = None
    response_format: str = ""
    error: str | None = None
    rejected: tuple[str, ...] = ()  # why each repaired reply was refused
    prompt: str = ""  # every text part sent, "[role]" before each message
    images: tuple[ImageInfo, ...] = ()  # one per image sent, in order
    raw_reply: str = ""  # the last reply received (truncated past 20 000 characters)
    parsed_reply: dict[str, Any] | None = None  # the validated reply, None on failure

    @field_validator("images", mode="before")
    @classmethod
    def _image_count(cls, value: Any) -> Any:
        # a client that only counts its images (before the models layer records each one)
        if isinstance(value, int):
            return tuple(ImageInfo(label=f"image-{i}") for i in range(value))
        return value


# ----------------------------------------------------------------------------- goals
class GoalRecord(Record):
    """A task goal in the scene frame (see brainnav.tasks.goals.Goal)."""

    kind: Literal["object", "point", "person", "motions"]
    label: str
    x: float
    y: float
    radius: float = 1.0
    object_id: str | None = None
    footprints: tuple[tuple[Point, ...], ...] = ()
    actions: tuple[str, ...] = ()
    walls: tuple[tuple[Point, ...], ...] = ()  # what can hide the object (logs before: none)
    group: int = 0  # an any-order group's number (0: in the task's order)

    def to_goal(self) -> Goal:
        return Goal(kind=self.kind, label=self.label, x=self.x, y=self.y, radius=self.radius,
                    object_id=self.object_id, footprints=self.footprints, actions=self.actions,
                    walls=self.walls, group=self.group)
