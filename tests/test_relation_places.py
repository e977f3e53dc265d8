"""Walls, corners, "under" and "between the two" (issue 23, item 1): read, resolved on built
maps (surface points and remembered footprints), generated as relation tasks where the true
geometry tells the goal apart, and an episode in a built room that succeeds with the words
and stops at the wrong one without them."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from brainnav import RunOptions
from brainnav.decision import rule_places
from brainnav.decision.rule_match import Matcher
from brainnav.language import parse
from brainnav.mapping.free_space import FreeSpaceBelief
from brainnav.memory import Memory, RememberedObject
from brainnav.memory.hippocampus import footprint_centre
from brainnav.run.runner import run_episode
from brainnav.tasks.task import Task
from brainnav.types import (
    Direction,
    Footprint,
    PerceivedObject,
    Perception,
    Pose,
    TargetSpec,
    ViewPerception,
)

ORIGIN = Pose(0.0, 0.0, 0.0)  # heading 0 looks along +y; +x is to the right
ROOM = Path(__file__).parent / "data" / "walls_room.yaml"
Point = tuple[float, float]


def _target(text: str) -> TargetSpec:
    subgoals = parse(text).subgoals
    assert len(subgoals) == 1 and len(subgoals[0].targets) == 1, subgoals
    return subgoals[0].targets[0]


def _thing(category: str, x: float, y: float, size: tuple[float, float] = (0.4, 0.4),
           base: float = 0.0, height: float = 0.6, facing: float = 0.0,
           footprint: bool = True) -> RememberedObject:
    """A remembered thing whose footprint centre is at (x, y) (seen from the origin: its
    position at the face nearer the origin is close by)."""
    told = Footprint(size[0], size[1], facing, base, height) if footprint else None
    return RememberedObject(category, None, None, (x, y), 0, 0.0, None, 0, footprint=told,
                            centre=(x, y) if footprint else None)


def _line(a: Point, b: Point, step: float = 0.1) -> tuple[Point, ...]:
    """Surface points every ``step`` metres from a to b."""
    n = max(1, round(math.dist(a, b) / step))
    return tuple((a[0] + (b[0] - a[0]) * i / n, a[1] + (b[1] - a[1]) * i / n)
                 for i in range(n + 1))


def _ground(target: TargetSpec, *objects: RememberedObject,
            surfaces: tuple[Point, ...] = ()) -> RememberedObject | None:
    return Matcher(None, 1.2).ground(target, objects, ORIGIN, ORIGIN, surfaces)


# a room: walls along y = 5 and x = 4 (the corner at (4, 5)), and x = -3
WALLS = _line((-3.0, 5.0), (4.0, 5.0)) + _line((4.0, -1.0), (4.0, 5.0)) \
    + _line((-3.0, -1.0), (-3.0, 5.0))


# ------------------------------------------------------------------------------ reading
@pytest.mark.parametrize(("text", "category", "near", "how", "also"), [
    ("go to the box under the table", "box", "table", "under", None),
    ("find the backpack underneath the desk", "backpack", "desk", "under", None),
    ("the trash can beneath the table", "trash_can", "table", "under", None),
    ("go to the table between the two chairs", "table", "chair", "between", "chair"),
    ("find the plant between both sofas", "plant", "sofa", "between", "sofa"),
    ("go to the chair between the table and the window", "chair", "table", "between",
     "window"),
])
def test_under_and_between_two_of_a_kind_are_read(text: str, category: str, near: str,
                                                 how: str, also: str | None) -> None:
    target = _target(text)
    assert (target.category, target.near, target.near_how, target.near_also) == (
        category, near, how, also)


@pytest.mark.parametrize(("text", "category", "place"), [
    ("go to the trash can in the corner", "trash_can", "corner"),
    ("the bookshelf against the wall", "bookshelf", "wall"),
    ("find the plant by the wall", "plant", "wall"),
    ("go to the chair in the far corner of the room", "chair", "corner"),
])
def test_corner_and_wall_are_places_of_the_target(text: str, category: str,
                                                  place: str) -> None:
    target = _target(text)
    assert (target.category, target.place, target.near) == (category, place, None)


# ---------------------------------------------------------------------- structure
def test_a_things_footprint_explains_its_surfaces_the_rest_is_structure() -> None:
    cabinet = _thing("cabinet", 0.0, 3.0, size=(0.9, 0.45), height=1.8)
    face = _line((-0.45, 2.77), (0.45, 2.77))  # its front, seen from the origin
    door = _thing("door", 2.0, 4.95, size=(1.0, 0.1), height=2.0)  # a panel on the wall
    left = rule_places.structure(face + WALLS, (cabinet, door))
    assert len(left) == len(WALLS)  # the cabinet's face is the cabinet; the door is wall
    assert not any(abs(p[1] - 2.77) < 0.01 and abs(p[0]) < 0.5 for p in left)


def test_against_the_wall_and_in_the_corner_on_a_built_map() -> None:
    walls = np.array(WALLS)
    corner = rule_places.Rect((3.7, 4.7), 0.4, 0.4)
    by_wall = rule_places.Rect((0.0, 4.7), 0.4, 0.4)
    middle = rule_places.Rect((0.5, 2.0), 0.4, 0.4)
    assert rule_places.place_fits(corner, "corner", walls)
    assert rule_places.place_fits(corner, "wall", walls)
    assert rule_places.place_fits(by_wall, "wall", walls)
    assert not rule_places.place_fits(by_wall, "corner", walls)
    assert not rule_places.place_fits(middle, "wall", walls)
    assert rule_places.place_fits(middle, "middle", walls)
    # a bookshelf backed up to the wall: the wall behind it is hidden, the run beside it
    # on the same line is what tells; its footprint (1 m wide, 0.35 deep) is what is measured
    hidden = tuple(p for p in WALLS if not (p[1] == 5.0 and -0.6 < p[0] < 0.6))
    shelf = rule_places.Rect((0.0, 4.8), 1.0, 0.35)
    assert rule_places.place_fits(shelf, "wall", np.array(hidden))


def test_a_wall_is_longer_than_the_thing_beside_it() -> None:
    """A thing's own face, unexplained (it was not reported), runs only as far as the thing:
    no wall; a wall goes on past its ends."""
    chair = rule_places.Rect((0.0, 2.0), 0.45, 0.45)
    own_face = np.array(_line((-0.22, 2.3), (0.22, 2.3), 0.05))
    assert not rule_places.place_fits(chair, "wall", own_face)
    assert rule_places.place_fits(chair, "wall", np.array(_line((-1.0, 2.3), (1.0, 2.3))))


def test_bits_of_two_far_walls_a_band_crosses_are_no_wall() -> None:
    """A band askew through the room meets the south wall near one end and the east wall
    near the other (language sensor-model run, "the trash can in the middle of the room"):
    only a run of points that reaches the thing, no gap over RUN_GAP, is its wall."""
    can = rule_places.Rect((1.0, 1.6), 0.36, 0.36)
    far = ((-0.3, -1.0), (-0.3, -0.9), (-0.2, -1.0), (-0.2, -0.9), (-0.1, -0.9), (3.3, 2.0),
           (3.6, 2.2), (3.6, 2.3))
    assert not rule_places.walls_beside(can, np.array(far), 1.0)
    assert rule_places.place_fits(can, "middle", np.array(far))


def test_the_trash_can_in_the_corner_not_the_nearer_one() -> None:
    corner, open_floor = _thing("trash_can", 3.7, 4.7), _thing("trash_can", 0.5, 1.5)
    target = _target("go to the trash can in the corner")
    assert _ground(target, open_floor, corner, surfaces=WALLS) is corner
    # the one seen so far is not in a corner: no goal yet, the search goes on
    assert _ground(target, open_floor, surfaces=WALLS) is None
    assert _ground(_target("go to the trash can against the wall"), open_floor, corner,
                   surfaces=WALLS) is corner
    assert _ground(_target("go to the trash can in the middle of the room"), corner,
                   open_floor, surfaces=WALLS) is open_floor


def test_furniture_is_no_wall_where_the_perceiver_tells_footprints() -> None:
    """A can beside a long cabinet in the middle of the room: the cabinet's face is a straight
    run of surface, longer than the can. With footprints it is the cabinet, and the can in
    the corner is the one; told no footprints, walls and furniture look alike (said)."""
    cabinet = _thing("cabinet", 0.5, 2.6, size=(1.8, 0.45), height=1.8)
    face = _line((-0.4, 2.37), (1.4, 2.37))
    by_cabinet = _thing("trash_can", 0.5, 2.0)
    corner = _thing("trash_can", 3.7, 4.7)
    target = _target("go to the trash can against the wall")
    assert _ground(target, by_cabinet, cabinet, surfaces=face + WALLS) is None
    assert _ground(target, by_cabinet, corner, cabinet, surfaces=face + WALLS) is corner
    blind = [_thing(o.category, *o.centre, footprint=False)  # type: ignore[misc]
             for o in (by_cabinet, corner, cabinet) if o.centre]
    matcher = Matcher(None, 1.2)
    found = matcher.ground(target, tuple(blind), ORIGIN, ORIGIN, face + WALLS)
    assert found is blind[0]  # the cabinet's face read as a wall: the nearer can
    assert any("no footprints" in note for note in matcher.take_notes())


# ---------------------------------------------------------------------------- under
def test_under_the_table_not_on_it_nor_beside_it() -> None:
    table = _thing("table", 2.0, 3.0, size=(1.2, 0.7), height=0.75)
    under = _thing("box", 2.1, 3.0, size=(0.5, 0.4), height=0.4)
    on = _thing("box", 1.8, 3.1, size=(0.3, 0.3), base=0.75, height=0.3)
    beside = _thing("box", 2.0, 1.9, size=(0.5, 0.4), height=0.4)
    assert _ground(_target("go to the box under the table"), beside, on, under, table) is under
    assert _ground(_target("go to the box on the table"), beside, under, on, table) is on
    assert _ground(_target("go to the box under the table"), beside, on, table) is None
    # no footprints told: centres within 0.8 m, on and under alike, and said
    blind = [_thing(o.category, *o.position, footprint=False)  # type: ignore[misc]
             for o in (beside, on, table) if o.position]
    matcher = Matcher(None, 1.2)
    assert matcher.ground(_target("go to the box under the table"), tuple(blind), ORIGIN,
                          ORIGIN) is blind[1]
    assert any("on and under look alike" in note for note in matcher.take_notes())


def test_between_the_two_chairs() -> None:
    chairs = _thing("chair", 0.0, 3.0), _thing("chair", 3.0, 3.0)
    middle, aside = _thing("table", 1.5, 3.1), _thing("table", 0.0, 1.0)
    target = _target("go to the table between the two chairs")
    assert _ground(target, aside, middle, *chairs) is middle
    # one chair seen: nothing is between two yet
    assert _ground(target, aside, middle, chairs[0]) is None


# ----------------------------------------------------------------- memory and the map
def test_memory_places_a_footprint_behind_the_face_it_saw() -> None:
    """A 1 x 0.4 m cabinet 3 m ahead, facing the robot: its nearest point is 2.8 m off, its
    footprint centre 3 m; memory keeps both (position at the face, centre behind it)."""
    footprint = Footprint(1.0, 0.4, 180.0, 0.0, 1.8)  # facing back at the robot
    centre = footprint_centre((0.0, 0.0), 0.0, 2.8, footprint)
    assert centre == pytest.approx((0.0, 3.0), abs=1e-3)
    memory = Memory()
    seen = PerceivedObject("cabinet", distance=2.8, bearing=0.0,
                           footprint=Footprint(1.0, 0.4, 180.0, 0.0, 1.8))
    view = ViewPerception(Direction.FRONT, 0.0, (seen,), True, 2.0)
    memory.observe(0, 0, ORIGIN, Perception((view,)))
    (obj,) = memory.objects
    assert obj.position == pytest.approx((0.0, 2.8))
    assert obj.centre == pytest.approx((0.0, 3.0), abs=1e-3)
    assert obj.footprint is not None and obj.footprint.facing == pytest.approx(180.0)


def test_the_belief_keeps_where_rays_ended_and_clears_what_they_pass() -> None:
    belief = FreeSpaceBelief()
    belief.observe_sight(0.0, 0.0, 0.0, [(0.0, 2.0)], 0.5)  # a walker 2 m ahead
    assert (0, 20) in belief.surfaces
    belief.observe_sight(0.0, 0.0, 0.0, [(0.0, 5.0)], 0.5)  # gone: the ray runs on
    assert (0, 20) not in belief.surfaces and (0, 50) in belief.surfaces


# ---------------------------------------------------------------------------- episodes
def _run(tmp_path: Path, instruction: str, goal: str) -> tuple[bool, str | None]:
    task = Task(f"walls-{goal}", str(ROOM), "relation", instruction, ({"object": goal},),
                max_steps=30)
    options = RunOptions(agent="brainnav", width=160, height=120, out=tmp_path, seed=0,
                         experience=False, reports=False)
    summary = run_episode(None, options, task=task)
    return summary.success, summary.failure


@pytest.mark.slow  # episodes in the simulator
def test_the_corner_and_under_in_a_built_room(tmp_path: Path) -> None:
    """tests/data/walls_room.yaml: two grey cans alike, one in the open near the start, one
    in the far corner; two brown boxes alike, one near the start, one under a table. The
    words find the far ones; without them the robot stops at the nearer look-alike."""
    assert _run(tmp_path / "a", "Go to the trash can in the corner.", "can-corner")[0]
    assert _run(tmp_path / "b", "Go to the trash can.", "can-corner") == (False,
                                                                          "stopped-wrong")
    assert _run(tmp_path / "c", "Go to the box under the table.", "box-under")[0]
    assert _run(tmp_path / "d", "Go to the box.", "box-under") == (False, "stopped-wrong")


def test_flat_kinds_are_part_of_their_wall() -> None:
    """Doors and windows are drawn against a wall (their footprints 0.1 m deep): the
    matcher counts them as wall (rule_places.FLAT), the generator never places them."""
    from brainnav.scene.library.objects import CATEGORIES

    for kind in ("door", "window"):
        assert CATEGORIES[kind].size[1] <= rule_places.FLAT


def test_the_rule_brain_warns_of_an_approximation_and_thinks_it(
        caplog: pytest.LogCaptureFixture) -> None:
    """A perceiver that tells no footprints (as a vision model's words): the rule brain says
    once, on the terminal (a warning) and in the step's thought, that walls and furniture
    look alike to it; with footprints it says nothing of the kind."""
    from brainnav.decision.base import DecisionContext
    from brainnav.decision.rule import RuleDecisionCenter
    from brainnav.mapping import DualMap

    def thoughts(footprint: Footprint | None) -> list[str]:
        center, state_map, memory = RuleDecisionCenter(), DualMap(0.5), Memory()
        instruction = "go to the trash can against the wall"
        center.plan(instruction)
        out = []
        for step in range(2):
            can = PerceivedObject("trash_can", "grey", None, 2.0, 0.0, footprint=footprint)
            sight = tuple((b, 3.0) for b in range(-35, 36, 5))
            views = tuple(ViewPerception(Direction(i), 90.0 * i, (can,) if i == 0 else (),
                                         True, 2.5, sight=sight) for i in range(4))
            seen = Perception(views)
            state = state_map.update(ORIGIN, seen)
            memory.observe(step, state.current, ORIGIN, seen)
            context = DecisionContext(step, instruction, ORIGIN, seen, state,
                                      memory.recall(state.current), 25 - step, 0.5)
            out.append(center.decide(context).thought)
        return out

    with caplog.at_level("WARNING", logger="brainnav.decision.rule"):
        first, second = thoughts(None)
    assert first.startswith("Note: 'trash can against the wall': the perceiver tells no "
                            "footprints"), first
    assert "Note:" not in second  # said once
    assert any("no footprints" in r.getMessage() for r in caplog.records)
    told = thoughts(Footprint(0.36, 0.36, 0.0, 0.0, 0.6))
    assert not any("Note:" in t for t in told), told
