"""Relations to landmarks and places (issue 23, item 1): the parser reads the target, how it
stands to a landmark (near_how) or where in the building it is (place); the rule brain's
matcher chooses the candidate that fits, from remembered positions and the free-space
belief's surfaces."""

from __future__ import annotations

from pathlib import Path

import pytest

from brainnav import RunOptions, ontology
from brainnav.decision.rule_match import Matcher, landmark_fits
from brainnav.language import parse
from brainnav.memory import RememberedObject
from brainnav.run.runner import run_episode
from brainnav.scene.layout import object_rooms
from brainnav.tasks.generate import _layout
from brainnav.tasks.task import Task
from brainnav.types import Pose, TargetSpec


def _target(text: str) -> TargetSpec:
    subgoals = parse(text).subgoals
    assert len(subgoals) == 1 and len(subgoals[0].targets) == 1, subgoals
    return subgoals[0].targets[0]


@pytest.mark.parametrize(("text", "category", "near", "how"), [
    ("go to the chair next to the table", "chair", "table", "next_to"),
    ("find the plant near the door", "plant", "door", "next_to"),
    ("the plant over by the desk", "plant", "desk", "next_to"),
    ("go to the lamp beside the sofa", "lamp", "sofa", "next_to"),
    ("go to the chair in front of the table", "chair", "table", "in_front_of"),
    ("find the chair behind the sofa", "chair", "sofa", "behind"),
    ("go to the chair on the far side of the table", "chair", "table", "behind"),
    ("go to the box under the table", "box", "table", "under"),
    ("go to the lamp on the table", "lamp", "table", "on"),
    ("I need you to find the box on top of the cabinet", "box", "cabinet", "on"),
    ("find the printer on the left of the door", "printer", "door", "left_of"),
    ("head to the plant to the right of the sofa", "plant", "sofa", "right_of"),
    ("find me the chair that's closest to the window", "chair", "window", "closest"),
    ("go to the chair furthest from the window", "chair", "window", "farthest"),
    ("go to the table where the flowerpot is placed", "table", "flowerpot", None),
])
def test_a_landmark_relation_is_read(text: str, category: str, near: str,
                                     how: str | None) -> None:
    target = _target(text)
    assert (target.category, target.near, target.near_how) == (category, near, how)


def test_between_two_landmarks_places_a_target() -> None:
    target = _target("go to the chair between the table and the window")
    assert (target.category, target.near, target.near_also, target.near_how) == (
        "chair", "table", "window", "between")
    assert _target("go to the table between the two chairs").near_also == "chair"
    # with nothing named before it, "between" is still where to go
    assert [t.category for t in parse("move between the box and the chair").subgoals[0]
            .targets] == ["box", "chair"]


@pytest.mark.parametrize(("text", "place"), [
    ("go to the trash can in the corner", "corner"),
    ("can you go to the bin that's in the corner?", "corner"),
    ("find the bookshelf against the wall", "wall"),
    ("the cabinet up against the back wall", "wall"),
    ("go to the table in the middle of the room", "middle"),
])
def test_walls_and_corners_are_places_not_targets(text: str, place: str) -> None:
    assert _target(text).place == place


def test_the_room_is_not_refused_as_a_target() -> None:
    assert _target("find the chairs in the room").category == "chair"
    assert _target("find the chair in this room").place is None
    # the side of the room is still a side of the way
    assert _target("walk to the chair on the left side of the room").relation == "left"


# ------------------------------------------------------------------------- the matcher
ORIGIN = Pose(0.0, 0.0, 0.0)  # heading 0 looks along +y; +x is to the right


def _obj(category: str, x: float, y: float, colour: str | None = None) -> RememberedObject:
    return RememberedObject(category, colour, None, (x, y), 0, 0.0, None, 0)


def _ground(target: TargetSpec, *objects: RememberedObject,
            surfaces: tuple[tuple[float, float], ...] = ()) -> RememberedObject | None:
    return Matcher(None, 1.2).ground(target, objects, ORIGIN, ORIGIN, surfaces)


def test_the_chair_next_to_the_table_is_chosen_not_the_nearer_one() -> None:
    near = _obj("chair", 0.0, 1.0)
    by_table = _obj("chair", 3.0, 4.0)
    table = _obj("table", 3.5, 4.5)
    assert _ground(_target("go to the chair next to the table"), near, by_table,
                   table) is by_table


def test_right_by_a_landmark_first_then_a_little_farther() -> None:
    """A chair within the near radius (1.2 m) of a table is preferred; with none, one within
    1.8 m will do (a big table's position is estimated at the face it was seen by)."""
    table = _obj("table", 3.0, 4.0)
    near_me, right_by = _obj("chair", 1.5, 3.6), _obj("chair", 4.0, 4.5)
    target = _target("go to the chair next to the table")
    assert _ground(target, near_me, right_by, table) is right_by
    assert _ground(target, near_me, table) is near_me
    assert _ground(target, _obj("chair", 0.0, 1.0), table) is None


def test_a_desk_is_a_table_but_not_every_table_is_the_desk() -> None:
    """Issue 23: "the plant over by the desk" went to the flowerpot on another table, the
    ontology reading desk as table. A desk answers to "table"; "the desk" is a desk that fits
    the words, else a table that does ("the desk that has a flower pot on it"; a building with
    no desks: its office tables are them); a desk landmark is a table while no desk is seen."""
    assert ontology.category_of("desk") == "desk" and ontology.category_of("table") == "table"
    assert ontology.answers_to("desk", "table") and not ontology.answers_to("table", "desk")
    desk, table = _obj("desk", 4.0, 0.0), _obj("table", 0.0, 2.0)
    assert _ground(_target("go to the desk"), table, desk) is desk
    assert _ground(_target("go to the desk"), table) is table  # no desk seen
    assert _ground(_target("go to the table"), desk) is desk
    plant, flowerpot = _obj("plant", 4.8, 0.6), _obj("flowerpot", 0.1, 2.1)
    target = _target("the plant over by the desk")
    assert _ground(target, flowerpot, plant, table, desk) is plant
    assert _ground(target, flowerpot, table) is flowerpot  # no desk seen: the table will do
    assert _ground(_target("the plant by the table"), flowerpot, plant, table, desk) \
        is flowerpot  # nearer, and a desk is a table too
    on_it = _target("walk over to the desk that has a flower pot on it")
    assert _ground(on_it, flowerpot, table, desk) is table  # no desk has one


@pytest.mark.slow  # an episode in the simulator
def test_the_plant_by_the_desk_in_the_lab(tmp_path: Path) -> None:
    """The lab has a table with a flowerpot on it (north-west) and two desks, a plant by the
    one in the south-east: "the plant over by the desk" is that plant, never the flowerpot."""
    layout = _layout("lab")
    assert [o.id for o in layout.objects if o.category == "desk"] == ["desk-long", "desk"]
    assert layout.object("table").category == "table"
    task = Task("lab-desk-plant", "lab", "targeted-search", "the plant over by the desk",
                ({"object": "plant"},), max_steps=50)
    options = RunOptions(agent="brainnav", width=160, height=120, out=tmp_path, seed=0,
                         experience=False, reports=False)
    summary = run_episode(None, options, task=task)
    assert summary.success, summary.failure


def test_a_landmark_not_yet_seen_grounds_nothing() -> None:
    assert _ground(_target("go to the chair next to the table"), _obj("chair", 0, 1)) is None


def test_sides_of_a_landmark_are_seen_from_the_start() -> None:
    sofa = _obj("sofa", 0.0, 4.0)
    front, back = _obj("chair", 0.0, 3.0), _obj("chair", 0.0, 5.2)
    left, right = _obj("chair", -1.2, 4.0), _obj("chair", 1.2, 4.0)
    chairs = (front, back, left, right, sofa)
    assert _ground(_target("go to the chair in front of the sofa"), *chairs) is front
    assert _ground(_target("find the chair behind the sofa"), *chairs) is back
    assert _ground(_target("go to the chair on the left of the sofa"), *chairs) is left
    assert _ground(_target("go to the chair to the right of the sofa"), *chairs) is right


def test_on_and_under_need_the_landmark_right_there() -> None:
    table = _obj("table", 2.0, 2.0)
    on, off = _obj("box", 2.1, 2.1), _obj("box", 0.0, 1.0)
    assert _ground(_target("go to the box on the table"), off, on, table) is on
    assert _ground(_target("go to the box under the table"), off, table) is None


def test_closest_and_farthest_from_a_landmark() -> None:
    window = _obj("window", 5.0, 0.0)
    a, b = _obj("chair", 4.0, 0.0), _obj("chair", 0.0, 1.0)
    assert _ground(_target("go to the chair closest to the window"), a, b, window) is a
    assert _ground(_target("go to the chair farthest from the window"), a, b, window) is b
    # one chair seen is the closest and the farthest of one: not yet a goal, unless it stands
    # right by a window (the words place it there)
    assert _ground(_target("go to the chair farthest from the window"), b, window) is None
    assert _ground(_target("go to the chair closest to the window"), b, window) is None
    assert _ground(_target("go to the chair closest to the window"), a, window) is a


def test_between_two_landmarks() -> None:
    sofa, table = _obj("sofa", 0.0, 4.0), _obj("table", 4.0, 4.0)
    mid, aside = _obj("chair", 2.0, 4.2), _obj("chair", 0.0, 1.0)
    target = _target("go to the chair between the sofa and the table")
    assert _ground(target, aside, mid, sofa, table) is mid
    assert landmark_fits((2.0, 7.0), "between", [(0.0, 4.0)], [(4.0, 4.0)], ORIGIN, 1.2) \
        is False


def _wall_points(y: float, xs: tuple[float, float]) -> tuple[tuple[float, float], ...]:
    return tuple((xs[0] + 0.1 * i, y) for i in range(round((xs[1] - xs[0]) / 0.1) + 1))


def test_walls_and_corners_from_the_surfaces_without_footprints() -> None:
    """A perceiver that tells no footprints (a vision model): every surface counts, a
    candidate is a small square at its position, those that fit are preferred, any else, and
    the matcher says so (rule_places; with footprints: tests/test_relation_places.py)."""
    wall = _wall_points(5.0, (-1.0, 4.0))  # a wall along y = 5 m
    side = tuple((4.0, y) for y, _ in _wall_points(0.0, (0.0, 5.0)))  # and one along x = 4 m
    surfaces = wall + side
    in_corner, open_floor = _obj("trash_can", 3.7, 4.7), _obj("trash_can", 0.0, 1.0)
    target = _target("go to the trash can in the corner")
    matcher = Matcher(None, 1.2)
    assert matcher.ground(target, (open_floor, in_corner), ORIGIN, ORIGIN, surfaces) \
        is in_corner
    assert any("no footprints" in n for n in matcher.take_notes())
    assert _ground(target, open_floor, surfaces=surfaces) is open_floor  # none fits: any
    # no surface seen at all: any one will do rather than none (said)
    assert _ground(target, open_floor) is open_floor


def test_a_room_after_a_thing_is_where_it_stands() -> None:
    assert _target("find the plant in the kitchen").place == "room:kitchen"
    assert _target("hey, go find the sink in the lab").place == "room:lab"
    # a room to go to, or one passed, is no place of the target
    assert _target("walk past the storage room to the window").place is None


@pytest.mark.parametrize(("text", "place"), [
    ("go to the kitchen and find the plant", "room:kitchen"),
    ("in the kitchen, find the plant", "room:kitchen"),
    ("In the kitchen find the plant.", "room:kitchen"),
    ("go to the kitchen. Find the plant.", "room:kitchen"),
    ("head into the meeting room and stand next to the plant", "room:meeting room"),
    ("enter the lab and go to the plant", "room:lab"),
    ("go down the hall into the lab and stop by the plant", "room:lab"),
    ("go to the kitchen, turn left and find the plant", "room:kitchen"),
    ("find the lab plant", "room:lab"),  # the room names the thing's own
    # its own words place it elsewhere, or the way leads out of the room: not in it
    ("go to the kitchen, then find a plant in the hallway", None),
    ("go into the lab, then down the hallway to the plant", None),
    ("go to the kitchen and find the plant in the corner", "corner"),
    ("go to the kitchen and find the plant in the office", "room:office"),
    # a room passed, left or come from is no place of the target
    ("walk past the storage room to the plant", None),
    ("leave the break room and go to the plant", None),
    ("get out of the bathroom and go to the plant", None),
    ("from the kitchen, go to the plant", None),
])
def test_a_room_said_before_a_thing_is_where_it_stands(text: str, place: str | None) -> None:
    """Issue 23: "go to the kitchen and find the plant" is the plant in the kitchen, as "the
    plant in the kitchen" is; unless the words mean two places."""
    assert _target(text).place == place


def test_each_room_places_the_things_after_it() -> None:
    goals = parse("go to the kitchen and find the plant and the chair, then go to the office "
                  "and find the box, then find the door").subgoals
    assert [(g.targets[0].category, g.targets[0].place) for g in goals] == [
        ("plant", "room:kitchen"), ("chair", "room:kitchen"), ("box", "room:office"),
        ("door", None)]
    # a person walks about: the room is where to look first, not where they must be
    (follow,) = parse("go to the kitchen and follow the person").subgoals
    assert follow.targets[0].place is None and "room:kitchen" in follow.hints


def _in(category: str, x: float, room: str) -> RememberedObject:
    return RememberedObject(category, None, None, (x, 1.0), 0, 0.0, None, 0, room=room)


def test_the_room_the_perceiver_tells_chooses_the_thing() -> None:
    target = _target("go to the sink in the lab")
    near, lab = _in("sink", 0.5, "washroom"), _in("sink", 4.0, "laboratory")
    assert _ground(target, near, lab) is lab  # "lab" is the buildings' "laboratory"
    assert _ground(target, near) is None  # another room's sink: keep looking
    # a perceiver that tells no rooms: the words cannot be checked, any sink will do
    assert _ground(target, _obj("sink", 0.5, 1.0)) is not None


@pytest.mark.slow  # an episode in the simulator
@pytest.mark.parametrize("text", ["Go to the table in the reception.",
                                  "Go to reception and find the table."])
def test_the_table_in_reception_not_the_nearer_one_in_the_lab(tmp_path: Path,
                                                               text: str) -> None:
    """random:1003 has two tables: one 2 m from the start in a laboratory, the other 5.6 m off
    in reception; the ground-truth perceiver tells each one's room, so the nearer is passed,
    whether the room is said after the table or before it."""
    task = Task("room-table", "random:1003", "targeted-search", text,
                ({"object": "table-2"},), max_steps=40)
    rooms = object_rooms(_layout(task.scene))
    assert (rooms["table-1"], rooms["table-2"]) == ("laboratory", "reception")
    options = RunOptions(agent="brainnav", width=160, height=120, out=tmp_path, seed=0,
                         experience=False, reports=False)
    assert run_episode(None, options, task=task).success


def test_the_language_suite_names(monkeypatch: pytest.MonkeyPatch) -> None:
    import brainnav.tasks.generate as generate
    from brainnav.errors import UsageError
    from brainnav.tasks.suites import load_suite

    asked: list[tuple[int, int]] = []
    monkeypatch.setattr(generate, "language_suite", lambda n, s: asked.append((n, s)) or [])
    for name in ("language", "language:5", "language:5@7"):
        load_suite(name)
    assert asked == [(20, 10_000), (5, 10_000), (5, 7)]  # val's scenes unless a seed is said
    with pytest.raises(UsageError, match="after 'language:'"):
        load_suite("language:x")
