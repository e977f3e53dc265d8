"""Value types passed between modules: poses, views, observations, macro actions.

Headings follow the paper's code: degrees, 0 = the robot's initial facing (+y, "north"),
clockwise positive, so 90 = +x ("east"), 180 = -y, 270 = -x. A heading h points along
(sin h, cos h).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum, IntEnum
from typing import Literal

import numpy as np


def normalize_heading(degrees: float) -> float:
    """Wrap a heading into [0, 360)."""
    wrapped = math.fmod(degrees, 360.0)
    if wrapped < 0:
        wrapped += 360.0
    # fmod of a tiny negative number can round to exactly 360
    return 0.0 if wrapped >= 360.0 else wrapped


def heading_difference(target: float, current: float) -> float:
    """Signed smallest turn from ``current`` to ``target`` in degrees, in (-180, 180]."""
    diff = normalize_heading(target - current)
    return diff - 360.0 if diff > 180.0 else diff


def heading_vector(degrees: float) -> tuple[float, float]:
    """Unit vector (dx, dy) a heading points along."""
    rad = math.radians(degrees)
    return math.sin(rad), math.cos(rad)


def heading_of(dx: float, dy: float) -> float:
    """Heading (degrees, clockwise from +y) of the direction (dx, dy)."""
    return normalize_heading(math.degrees(math.atan2(dx, dy)))


@dataclass(frozen=True, slots=True)
class Pose:
    """A planar pose: position in metres and absolute heading in degrees (see module doc)."""

    x: float
    y: float
    heading: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "heading", normalize_heading(self.heading))

    @property
    def position(self) -> np.ndarray:
        return np.array([self.x, self.y])

    def distance_to(self, other: Pose | tuple[float, float]) -> float:
        ox, oy = (other.x, other.y) if isinstance(other, Pose) else other
        return math.hypot(ox - self.x, oy - self.y)

    def moved(self, distance: float, turn: float = 0.0) -> Pose:
        """The pose after turning by ``turn`` degrees (clockwise) then moving ``distance``."""
        heading = normalize_heading(self.heading + turn)
        dx, dy = heading_vector(heading)
        return Pose(self.x + distance * dx, self.y + distance * dy, heading)

    def bearing_to(self, x: float, y: float) -> float:
        """Bearing of a point relative to this pose's facing, degrees in (-180, 180]."""
        return heading_difference(heading_of(x - self.x, y - self.y), self.heading)

    def relative_to(self, origin: Pose) -> Pose:
        """This pose expressed in the frame of ``origin`` (origin at (0, 0), facing 0)."""
        fx, fy = heading_vector(origin.heading)
        dx, dy = self.x - origin.x, self.y - origin.y
        return Pose(dx * fy - dy * fx, dx * fx + dy * fy, self.heading - origin.heading)

    def in_world(self, origin: Pose) -> Pose:
        """Inverse of :meth:`relative_to`: a pose given in ``origin``'s frame, in the world."""
        fx, fy = heading_vector(origin.heading)
        return Pose(origin.x + self.x * fy + self.y * fx, origin.y - self.x * fx + self.y * fy,
                    self.heading + origin.heading)

    def to_dict(self) -> dict[str, float]:
        return {"x": self.x, "y": self.y, "heading": self.heading}


#: The name of a view in logs, prompts and the simulator's cameras.
DirectionLabel = Literal["front", "right", "back", "left"]


class Direction(IntEnum):
    """The four views, in the paper's order (the robot turns clockwise to take them)."""

    FRONT = 0
    RIGHT = 1
    BACK = 2
    LEFT = 3

    @property
    def offset(self) -> float:
        """Heading offset of this view from the robot's facing, in degrees."""
        return 90.0 * int(self)

    @property
    def label(self) -> DirectionLabel:
        return _DIRECTION_LABELS[self]

    @property
    def turns(self) -> tuple[MacroAction, ...]:
        """The macro turns that face this view's direction (the one direction-to-turns table)."""
        return _DIRECTION_TURNS[self]

    @classmethod
    def towards(cls, degrees: float) -> Direction:
        """The view nearest a heading change (degrees clockwise), snapped to quarter turns."""
        return cls(round(heading_difference(degrees, 0.0) / 90.0) % 4)


class MacroAction(Enum):
    """The paper's macro actions. ``value`` is the name used in logs, prompts and the CLI."""

    FORWARD = "forward"
    TURN_LEFT = "turn_left"
    TURN_RIGHT = "turn_right"
    TURN_AROUND = "turn_around"
    BACKWARD = "backward"
    STOP = "stop"

    @property
    def turn(self) -> float:
        """Clockwise turn in degrees this action makes before any translation."""
        return _TURNS.get(self, 0.0)

    @property
    def translation(self) -> int:
        """+1 forward, -1 backward, 0 none, in units of the step length."""
        return {MacroAction.FORWARD: 1, MacroAction.BACKWARD: -1}.get(self, 0)

    @classmethod
    def parse(cls, text: str) -> MacroAction:
        key = text.strip().lower().replace("-", "_").replace(" ", "_")
        for action in cls:
            if key in (action.value, action.name.lower()):
                return action
        raise ValueError(f"unknown macro action {text!r}; one of {[a.value for a in cls]}")


_TURNS = {
    MacroAction.TURN_LEFT: -90.0,
    MacroAction.TURN_RIGHT: 90.0,
    MacroAction.TURN_AROUND: 180.0,
}
_DIRECTION_LABELS: dict[Direction, DirectionLabel] = {
    Direction.FRONT: "front",
    Direction.RIGHT: "right",
    Direction.BACK: "back",
    Direction.LEFT: "left",
}
_DIRECTION_TURNS: dict[Direction, tuple[MacroAction, ...]] = {
    Direction.FRONT: (),
    Direction.RIGHT: (MacroAction.TURN_RIGHT,),
    Direction.BACK: (MacroAction.TURN_AROUND,),
    Direction.LEFT: (MacroAction.TURN_LEFT,),
}

#: Index of each action in the Gymnasium action space.
ACTIONS: tuple[MacroAction, ...] = tuple(MacroAction)


@dataclass(frozen=True, slots=True)
class Footprint:
    """The floor a thing covers and how high it stands: a ``width`` x ``depth`` rectangle
    (metres) whose depth axis points along ``facing`` (degrees clockwise, as headings: from the
    view's centre in a perception, absolute, odometry frame, in memory), from ``base`` to
    ``base + height`` above the floor. What tells a wall from the things standing by it (what
    no thing's footprint covers is structure), and "under" from "on"."""

    width: float
    depth: float
    facing: float = 0.0
    base: float = 0.0
    height: float = 0.0

    @property
    def top(self) -> float:
        return self.base + self.height


@dataclass(frozen=True, slots=True)
class ObjectSighting:
    """Ground truth about one object seen in a view (the simulator's, never a camera's)."""

    object_id: str
    category: str
    colour: str | None
    name: str | None
    distance: float  # metres from the camera to the nearest point of the object's footprint
    bearing: float  # degrees, relative to the view's centre, clockwise positive
    visible_fraction: float  # share of the object's sample points in the frustum and unoccluded
    label: str | None = None  # the scene's own free-text label ("red fire extinguisher")
    attributes: tuple[str, ...] = ()  # the scene's free-text attributes ("metal", "small")
    room: str = ""  # the type of the room it stands in ("kitchen"), "" outside rooms
    footprint: Footprint | None = None  # facing from the view's centre


@dataclass(frozen=True, eq=False)
class View:
    """What one camera gives: a colour image and, where the robot has a depth camera, depth."""

    direction: Direction
    heading: float  # absolute heading the camera looked along, odometry frame
    rgb: np.ndarray  # (H, W, 3) uint8
    depth: np.ndarray | None = None  # (H, W) float32 metres


@dataclass(frozen=True, eq=False)
class ViewTruth:
    """What the simulator knows about one view and no camera could tell."""

    objects: tuple[ObjectSighting, ...] = ()
    free_distance: float = math.inf  # metres the robot's footprint can travel along the view
    #: (bearing from the view's centre, degrees clockwise; metres to the first surface at
    #: camera height, inf for none) across the field of view: what the view can see into
    sight: tuple[tuple[float, float], ...] = ()
    segmentation: np.ndarray | None = None  # (H, W) int32 instance index, -1 = none


@dataclass(frozen=True, eq=False)
class SimTruth:
    """The simulator's privileged truth about one observation, view by view.

    Kept apart from the views so that only the parts that say they read it (the ground-truth
    perceiver, the oracle baseline, the judge) can: a real robot's observation has none.
    """

    views: tuple[ViewTruth, ...]
    instance_names: tuple[str, ...] = ()  # segmentation index -> object id

    def view(self, direction: Direction) -> ViewTruth:
        return self.views[int(direction)]


@dataclass(frozen=True, eq=False)
class Observation:
    """What the robot senses at one step: four views, the odometry pose and, from a
    simulator only, its truth."""

    views: tuple[View, ...]
    pose: Pose  # odometry, frame anchored at the start pose
    time: float = 0.0  # seconds since the episode began
    truth: SimTruth | None = None  # filled by the simulator alone

    def view(self, direction: Direction) -> View:
        return self.views[int(direction)]


@dataclass(frozen=True, slots=True)
class NavGoalOutcome:
    """What one Nav2 ``NavigateToPose`` goal did (``--motion nav2``): a macro action sent to
    a navigation stack instead of driven on ``/cmd_vel`` (see brainnav.ros2.nav2)."""

    status: str  # succeeded | aborted | canceled | rejected | no server
    frame: str  # the goal pose's frame: odom or map
    goal: tuple[float, float, float]  # x, y (m) and yaw (rad, CCW) in ``frame`` (REP 103)
    distance_remaining: float | None = None  # metres, from the last feedback (None: none came)
    recoveries: int = 0  # number_of_recoveries of the last feedback
    navigation_time: float = 0.0  # seconds, from the last feedback
    feedback: int = 0  # feedback messages received
    error_code: int = 0  # the result's error_code (0: none)
    error_msg: str = ""
    cancel_reason: str = ""  # why BrainNav cancelled the goal ("" when it did not)


@dataclass(frozen=True, slots=True)
class MotionResult:
    """What executing one macro action did."""

    action: MacroAction
    pose: Pose  # odometry after the action
    collided: bool = False
    obstacle: str | None = None  # id of what was hit
    distance_moved: float = 0.0  # metres actually travelled (ground truth)
    angle_turned: float = 0.0  # degrees actually turned (ground truth, clockwise)
    duration: float = 0.0  # simulated or wall seconds the motion took
    true_pose: Pose | None = None  # ground truth after the action, where known (simulator)
    nav2: NavGoalOutcome | None = None  # the Nav2 goal that carried it out (--motion nav2)


# --------------------------------------------------------------------------- perception
@dataclass(frozen=True, slots=True)
class PerceivedObject:
    """One object a perceiver reports in a view (a vision model fills the same fields).

    ``label`` is the free text the perceiver used; ``category`` is the ontology kind that label
    fits (:mod:`brainnav.ontology`) or, when none fits, the label's own words as a slug
    ("fire_hydrant"), never a kind it was forced into (:attr:`in_ontology` tells which).
    """

    category: str  # ontology kind, e.g. "trash_can", or the label slugged when none fits
    colour: str | None = None
    name: str | None = None  # e.g. "main door"
    distance: float | None = None  # metres, None when the perceiver cannot tell
    bearing: float = 0.0  # degrees from the view's centre, clockwise positive
    label: str = ""  # free text as perceived ("blue plastic bin")
    attributes: tuple[str, ...] = ()  # free words: colour, material, size ("plastic", "small")
    #: the type of room it stands in ("kitchen"), where the perceiver can tell (the ground
    #: truth perceiver, from the building's rooms); "" when it cannot
    room: str = ""
    #: the floor it covers (facing from the view's centre) and its heights, where the
    #: perceiver can tell (the ground truth can; a vision model's words do not): None else
    footprint: Footprint | None = None

    @property
    def in_ontology(self) -> bool:
        from brainnav.ontology import KINDS  # the ontology is data; imported late, no cycle

        return self.category in KINDS

    @property
    def words(self) -> str:
        """What to match a description against: the label, else colour and category."""
        return object_words(self.label, self.colour, self.category)


def object_words(label: str, colour: str | None, category: str) -> str:
    """An object's words to match a description against: its label, else colour and kind."""
    if label:
        return label
    return " ".join(w for w in ((colour or "").replace("_", " "), category.replace("_", " "))
                    if w)


@dataclass(frozen=True, slots=True)
class ViewPerception:
    """What one of the four views shows: objects, whether the way is walkable and how far."""

    direction: Direction
    heading: float  # absolute heading (odometry frame) of the view's centre
    objects: tuple[PerceivedObject, ...]
    walkable: bool
    free_distance: float  # metres the robot could drive along the view
    description: str = ""
    #: (bearing from the view's centre, degrees clockwise; metres seen clear) across the
    #: view: how far it looks into the room (a depth camera's or the simulator's rays);
    #: empty when the perceiver cannot tell (a vision model's words)
    sight: tuple[tuple[float, float], ...] = ()


@dataclass(frozen=True, slots=True)
class Perception:
    """The Visual Cortex Perception Engine's output for one observation."""

    views: tuple[ViewPerception, ...]

    def view(self, direction: Direction) -> ViewPerception:
        return self.views[int(direction)]


# ----------------------------------------------------------------------------- decisions
class SubgoalKind(Enum):
    REACH = "reach"  # go to an object
    BETWEEN = "between"  # go to the middle of two objects
    FOLLOW = "follow"  # find a person and follow them
    MOTIONS = "motions"  # carry out literal motion commands ("move forward, turn left")
    PASS = "pass"  # go by an object and carry on beyond it ("pass the printer")
    ALONG = "along"  # keep going along a wall or corridor until a target, or the way ends
    STOP = "stop"  # stop (and wait) where the robot is
    #: go back to a remembered place: the start (no targets) or where a named object is
    RETURN = "return"
    TEXT = "text"  # the instruction in words, for a planner that reads it itself (a model)


@dataclass(frozen=True, slots=True)
class TargetSpec:
    """An object the instruction refers to: its words and, where they fit, the ontology.

    ``category`` is an ontology kind, or "" for a target known only by its words (``text``),
    as a model plans it ("the red fire hose reel"). Spatial qualifiers: ``relation`` is a
    direction relative to the start ("left", "back" for "the bin behind you"), ``near`` what
    it stands next to, ``ordinal`` which one in the order they come ("the second door" = 2),
    ``extreme`` "far" or "near" ("the table at the far end").
    """

    category: str
    colour: str | None = None
    name: str | None = None  # a proper name to match ("main door")
    #: where, relative to the start: "left_front", "right", ...; or, as a model plans it, free
    #: words ("next to the window"), told apart by the space
    relation: str | None = None
    near: str | None = None  # what it stands with ("the table where the flowerpot is")
    text: str = ""  # the phrase it came from
    attributes: tuple[str, ...] = ()  # free words beyond the colour ("metal", "small")
    ordinal: int | None = None  # 1-based: "the second door on the left" -> 2
    extreme: Literal["far", "near"] | None = None  # "the table at the far end" -> "far"
    #: planned in free words (a model's plan): ``text`` is the description as said, and
    #: describe() gives it, not the kind's name ("lava lamp", not "lamp")
    free_words: bool = False
    #: what it must not be ("the chair that is not red", "don't go to the window"): each a
    #: description whose category "" means the target's own; such an object is never a goal
    excluded: tuple[TargetSpec, ...] = ()
    #: how it stands to ``near`` (see :data:`LANDMARK_RELATIONS`): "next_to" for "by the
    #: desk", "on" for "the box on the table", "closest" for "the chair closest to the
    #: window"; None is the old "with" (within reach, any side)
    near_how: str | None = None
    #: a second landmark, for "the chair between the sofa and the table" (near_how "between")
    near_also: str | None = None
    #: a place in the building it stands at: "wall" ("against the wall"), "corner", "middle",
    #: or a room, "room:kitchen" ("the plant in the kitchen")
    place: str | None = None

    def describe(self) -> str:
        free = self.relation is not None and " " in self.relation.strip()
        if not self.category or (self.free_words and self.text):
            return (self.text or "something") + (f", {self.relation}" if free else "") + \
                _free_qualifiers(self)
        words = [self.colour.replace("_", " ") if self.colour else "",
                 self.name or self.category.replace("_", " ")]
        text = " ".join(w for w in words if w)
        if self.ordinal:
            text = f"{_ORDINAL_WORDS.get(self.ordinal, f'#{self.ordinal}')} {text}"
        if self.extreme:
            text += f" at the {self.extreme} end"
        if self.relation:
            text += f", {self.relation}" if free else \
                f" on the {self.relation.replace('_', ' ')}"
        if self.near:
            how = LANDMARK_RELATIONS.get(self.near_how or "", "with")
            text += f" {how} the {self.near.replace('_', ' ')}"
            if self.near_also:
                text += f" and the {self.near_also.replace('_', ' ')}"
        if self.place:
            room = self.place.removeprefix("room:")
            text += f" {PLACE_WORDS.get(self.place, 'in the ' + room)}"
        for other in self.excluded:
            text += f", not the {other.describe() if other.category else _trait(other)}"
        return text


def _free_qualifiers(spec: TargetSpec) -> str:
    """A free-words target's landmark and exclusions, as a model planned them."""
    said = (spec.relation or "").lower()
    text = f", by the {spec.near}" if spec.near and spec.near.lower() not in said else ""
    return text + "".join(f", not the {x.text or x.describe()}" for x in spec.excluded)


def _trait(spec: TargetSpec) -> str:
    """ "red one", "one on the left": an excluded description of the target's own kind."""
    said = " ".join(w for w in (spec.colour or "", "one") if w).replace("_", " ")
    return said + (f" on the {spec.relation.replace('_', ' ')}" if spec.relation else "")


#: How a target may stand to a landmark, and the words describe() gives it.
LANDMARK_RELATIONS = {"next_to": "next to", "in_front_of": "in front of", "behind": "behind",
                      "under": "under", "on": "on", "left_of": "on the left of",
                      "right_of": "on the right of", "closest": "closest to",
                      "farthest": "farthest from", "between": "between"}
#: Places in the building a target may stand at (the free-space belief tells them).
PLACE_WORDS = {"wall": "against the wall", "corner": "in the corner",
               "middle": "in the middle of the room"}

_ORDINAL_WORDS = {1: "first", 2: "second", 3: "third", 4: "fourth", 5: "fifth"}


@dataclass(frozen=True, slots=True)
class MotionCommand:
    """One literal motion of an instruction: a macro action done once, or a straight move over
    a distance in metres ("move forward 2 metres"). A distance becomes steps only when the
    robot's step length is known (:meth:`actions`), never at parse time."""

    action: MacroAction
    distance_m: float | None = None

    def __post_init__(self) -> None:
        if self.distance_m is not None and (not self.action.translation
                                            or not self.distance_m > 0):
            raise ValueError(f"a distance needs a straight move and more than 0 m, not "
                             f"{self.action.value} over {self.distance_m} m")

    def actions(self, step_length: float) -> tuple[MacroAction, ...]:
        """The macro actions on a robot whose moves are ``step_length`` metres (at least one)."""
        if self.distance_m is None:
            return (self.action,)
        return (self.action,) * max(1, round(self.distance_m / step_length))

    def describe(self) -> str:
        words = self.action.value.replace("_", " ")
        return words if self.distance_m is None else f"{words} {self.distance_m:g} m"


@dataclass(frozen=True, slots=True)
class Subgoal:
    kind: SubgoalKind
    text: str  # the clause of the instruction (the whole instruction for TEXT)
    targets: tuple[TargetSpec, ...] = ()
    motions: tuple[MotionCommand, ...] = ()
    hints: tuple[str, ...] = ()  # "turn_left", "turn_right", "avoid_obstacle", "corridor", ...
    distance_m: float | None = None  # how far, where the instruction says ("3 m past the door")
    #: 0: in the order said; n > 0: one of the n-th set of go-tos said "in any order" (the
    #: consecutive subgoals of one group are visited in whichever order is shortest)
    group: int = 0

    @classmethod
    def in_words(cls, text: str) -> Subgoal:
        """A subgoal that is only words, with no closed vocabulary: what a model reads."""
        return cls(SubgoalKind.TEXT, text.strip())

    def commands(self, step_length: float) -> tuple[MacroAction, ...]:
        """The literal motions as macro actions of ``step_length`` metres each."""
        return tuple(a for m in self.motions for a in m.actions(step_length))

    def describe(self) -> str:
        if self.kind is SubgoalKind.TEXT:
            return self.text
        if self.kind is SubgoalKind.MOTIONS:
            return "do: " + ", ".join(m.describe() for m in self.motions)
        if self.kind is SubgoalKind.BETWEEN:
            return "go between " + " and ".join(t.describe() for t in self.targets)
        if self.kind is SubgoalKind.FOLLOW:
            return "find and follow " + self.targets[0].describe()
        if self.kind is SubgoalKind.STOP:
            return "stop here"
        if self.kind is SubgoalKind.RETURN:
            return "return to " + (self.targets[0].describe() if self.targets else "the start")
        if self.kind is SubgoalKind.PASS:
            return "pass " + (self.targets[0].describe() if self.targets else "by")
        if self.kind is SubgoalKind.ALONG:
            until = (" until " + self.targets[0].describe()) if self.targets else \
                " until the way ends"
            return "keep going along" + until
        if not self.targets:
            return self.text
        return "go to " + self.targets[0].describe()


class ActionKind(Enum):
    MOVE = "move"  # to an adjacent candidate place (relative orientation)
    BACKTRACK = "backtrack"  # along a shortest path to a known place (absolute orientation)
    MACRO = "macro"  # literal macro actions
    STOP = "stop"


@dataclass(frozen=True, slots=True)
class Action:
    kind: ActionKind
    place: int | None = None  # target place id for MOVE / BACKTRACK
    path: tuple[int, ...] = ()  # place ids from the current place to the target (BACKTRACK)

    def describe(self) -> str:
        if self.kind is ActionKind.MOVE:
            return f"move to place {self.place}"
        if self.kind is ActionKind.BACKTRACK:
            return f"backtrack to place {self.place} via {list(self.path)}"
        return str(self.kind.value)


@dataclass(frozen=True, slots=True)
class Decision:
    """The Prefrontal Decision Center's output: the same shape for the rule planner and a model."""

    thought: str
    plan: tuple[str, ...]
    action: Action
    commands: tuple[MacroAction, ...]  # the motion commands it expects the action to take
    subgoal_index: int = 0
