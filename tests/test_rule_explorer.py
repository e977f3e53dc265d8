"""The rule brain's explorer (issue 24): frontiers scored by what was seen near them, by
meaning; one target kept once headed for; "reached" by the views' footprint distance."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import numpy.typing as npt
import pytest

from brainnav.decision.rule import RuleDecisionCenter, RuleSettings
from brainnav.decision.rule_frontier import FrontierSearch, _planned, path_to_follow
from brainnav.decision.rule_match import KEEP_SLACK, Matcher
from brainnav.decision.rule_semantic import (
    ELSEWHERE_SHARE,
    NEXT_SHARE,
    SemanticPrior,
    combined,
    elsewhere_prior,
    evidence_prior,
    queries,
    rooms_named,
    target_words,
)
from brainnav.grounding import Grounder
from brainnav.language import parse
from brainnav.mapping import MapState
from brainnav.mapping.free_space import FreeSpaceBelief
from brainnav.mapping.frontier import Frontier
from brainnav.memory import RememberedObject
from brainnav.types import ActionKind, PerceivedObject, Pose, TargetSpec
from test_rule import Episode, perception

#: Kinds as unit vectors: chair and desk go together, the sink stands apart.
VECTORS = {"chair": (1.0, 0.0, 0.0), "desk": (0.8, 0.6, 0.0), "sink": (0.0, 0.0, 1.0),
           "office": (0.6, 0.8, 0.0)}


class FakeEmbedder:
    name = "fake"
    dimension = 3

    def embed(self, texts: Sequence[str]) -> npt.NDArray[np.float32]:
        rows = [VECTORS.get(t, (0.0, 1.0, 0.0)) for t in texts]
        return np.array(rows, dtype=np.float32)


def _seen(category: str, x: float, y: float, colour: str | None = None) -> RememberedObject:
    return RememberedObject(category, colour, None, (x, y), 0, 0.0, 1.0, 0)


def test_the_target_is_looked_for_by_its_kind_and_the_next_one_at_a_share() -> None:
    (first, second) = parse("First walk to the blue chair, then go to the sink.").subgoals
    assert target_words(first.targets[0]) == "chair"  # not "blue chair": colour says nowhere
    assert queries(first, (second,)) == [("chair", 1.0), ("sink", NEXT_SHARE)]
    office = parse("Find the chair in the office.").subgoals[0]
    assert ("office", 1.0) in queries(office)


def test_a_frontier_beside_related_things_is_worth_more() -> None:
    prior = SemanticPrior(Grounder(FakeEmbedder()))
    score = prior.prior([("chair", 1.0)], [_seen("desk", 5.0, 0.0), _seen("sink", -5.0, 0.0)])
    assert score is not None
    assert score((5.0, 1.0)) > score((-5.0, 1.0)) == 1.0  # by the desk, not by the sink
    assert score((5.0, 1.0)) > score((5.0, 2.0)) > 1.0  # the nearer it, the more
    assert score((20.0, 0.0)) == 1.0  # nothing known near it
    # nothing related seen, or no grounder: gain alone decides
    assert prior.prior([("chair", 1.0)], [_seen("sink", 0.0, 0.0)]) is None
    assert SemanticPrior(None).prior([("chair", 1.0)], [_seen("desk", 0.0, 0.0)]) is None


def test_the_room_named_draws_the_search_too() -> None:
    prior = SemanticPrior(Grounder(FakeEmbedder()))
    score = prior.prior([("sink", 1.0), ("office", 1.0)], [_seen("desk", 3.0, 0.0)])
    assert score is not None and score((3.0, 0.5)) > 1.0


def test_the_search_heads_for_the_frontier_the_prior_favours() -> None:
    state = MapState(current=0, heading=0.0, candidates=(), places=(), edges=(),
                     has_coordinates=True, has_topology=True)
    # two frontiers of equal gain, equally far, east and west
    east = Frontier((4, 0), 30, tuple((i, 0) for i in range(5)))
    west = Frontier((-4, 0), 30, tuple((-i, 0) for i in range(5)))
    search = FrontierSearch()
    prior = SemanticPrior(Grounder(FakeEmbedder())).prior(
        [("chair", 1.0)], [_seen("desk", -2.0, 0.5)])
    assert search._choose([east, west], state, None, {}, prior) is west
    search.reset()
    assert search._choose([east, west], state, None, {}, None) is east  # gain alone: first


def test_a_landmark_or_a_room_the_words_name_draws_the_search_to_what_was_seen() -> None:
    brain = RuleDecisionCenter()
    plant, chair = _seen("plant", 4.0, 0.0), _seen("chair", -4.0, 0.0)
    copier = RememberedObject("copier", None, None, (0.0, 6.0), 0, 0.0, 1.0, 0,
                              room="copy room")
    seen = SimpleNamespace(recall=SimpleNamespace(objects=(plant, chair, copier)))

    def anchors(text: str) -> list[tuple[tuple[float, float], float]]:
        return brain._anchors(parse(text).subgoals[0], seen)  # type: ignore[arg-type]

    assert anchors("Go to the chair in front of the plant.") == [((4.0, 0.0), 1.0)]
    assert anchors("Find the chair in the print room.") == [((0.0, 6.0), 1.0)]
    # "farthest from" says nothing of where to look; a landmark not seen yet: the chairs
    # seen may stand by it, at half share
    assert anchors("Go to the chair farthest from the plant.") == []
    assert anchors("Go to the chair next to the sofa.") == [((-4.0, 0.0), 0.5)]
    prior = evidence_prior([((4.0, 0.0), 1.0)], weight=1.0)
    assert prior is not None
    assert prior((4.5, 0.0)) > prior((5.5, 0.0)) > prior((-4.0, 0.0)) == 1.0
    assert evidence_prior([]) is None and combined(None, None) is None
    both = combined(prior, lambda at: 2.0)
    assert both is not None and both((4.0, 0.0)) == pytest.approx(4.0)


def _in(room: str, category: str, x: float, y: float) -> RememberedObject:
    return RememberedObject(category, None, None, (x, y), 0, 0.0, 1.0, 0, room=room)


def test_the_rooms_named_are_the_places_and_the_hints() -> None:
    assert rooms_named(parse("Go to the cabinet in the storage room.").subgoals[0]) == \
        ["storage room"]
    assert rooms_named(parse("Go to the chair next to the plant.").subgoals[0]) == []


def test_a_frontier_in_another_room_than_the_one_named_is_worth_less() -> None:
    # a kitchen north, a corridor through the middle, the storage room's things south
    seen = [_in("kitchen", "sink", 0.0, 4.0), _in("", "sign", 0.0, 0.0),
            _in("store room", "box", 0.0, -4.0)]
    prior = elsewhere_prior(seen, ["storage room"])
    assert prior is not None
    assert prior((0.0, 3.5)) == pytest.approx(ELSEWHERE_SHARE)  # beside the kitchen's sink
    assert prior((0.0, 0.5)) == 1.0  # the corridor leads anywhere
    assert prior((0.0, -3.5)) == 1.0  # the room named, said otherwise ("store room")
    assert prior((9.0, 9.0)) == 1.0  # beside nothing seen: nothing known
    # the nearest seen thing tells the room: the corridor's sign, not the sink past it
    assert prior((0.0, 1.5)) == 1.0


def test_no_room_named_or_no_rooms_told_leave_the_frontiers_alone() -> None:
    kitchen = [_in("kitchen", "sink", 0.0, 4.0)]
    assert elsewhere_prior(kitchen, []) is None
    assert elsewhere_prior([_seen("sink", 0.0, 4.0)], ["office"]) is None
    assert elsewhere_prior(kitchen, ["office"], share=1.0) is None


def test_the_search_for_a_thing_in_a_room_leaves_the_other_rooms_for_the_corridor() -> None:
    state = MapState(current=0, heading=0.0, candidates=(), places=(), edges=(),
                     has_coordinates=True, has_topology=True)
    # the kitchen's doorway east, a little more to see; the corridor on west
    kitchen = Frontier((4, 0), 36, tuple((i, 0) for i in range(5)))
    corridor = Frontier((-4, 0), 30, tuple((-i, 0) for i in range(5)))
    prior = elsewhere_prior([_in("kitchen", "fridge", 2.5, 0.0), _in("", "sign", -2.5, 0.0)],
                            ["storage room"])
    assert FrontierSearch()._choose([kitchen, corridor], state, None, {}, prior) is corridor
    assert FrontierSearch()._choose([kitchen, corridor], state, None, {}, None) is kitchen


def test_the_one_headed_for_is_kept_while_not_much_farther() -> None:
    matcher = Matcher(None, 1.2)
    grey = TargetSpec("trash_can", "grey")
    near, far = _seen("trash_can", 1.0, 0.0, "grey"), _seen("trash_can", 0.0, 2.5, "grey")
    here = Pose(0.0, 0.0, 0.0)
    assert matcher.ground(grey, (near, far), here, here) is near
    # blocked on the way to the far one, it does not switch to the nearer one
    assert matcher.ground(grey, (near, far), here, here, keep=far) is far
    # ... unless the other is much nearer
    farther = _seen("trash_can", 0.0, 1.0 + KEEP_SLACK + 0.5, "grey")
    assert matcher.ground(grey, (near, farther), here, here, keep=farther) is near
    # a memory of it moved a little (a new sighting averaged in) is still the one
    moved = _seen("trash_can", 0.3, 2.6, "grey")
    assert matcher.ground(grey, (near, moved), here, here, keep=far) is moved


@pytest.mark.parametrize(("seen", "where", "stops"), [
    (0.85, 0.0, True), (0.95, 0.0, False), (0.85, 2.0, False)])
def test_reached_by_the_views_footprint_distance(seen: float, where: float,
                                                 stops: bool) -> None:
    # the perceiver's distance is to the object's nearest point, as the success test's is;
    # a bin alike seen elsewhere than the one remembered is not it
    episode = Episode("Find a blue trash can.")
    episode.center = RuleDecisionCenter(RuleSettings(footprint_reach=0.9))
    episode.center.plan(episode.instruction)
    far = {0: [PerceivedObject("trash_can", "blue", None, 3.0, 0.0)]}
    episode.decide(Pose(0, 0, 0), perception(Pose(0, 0, 0), objects=far))  # remembered
    here = Pose(where, 3.0 - seen, 0)
    ahead = {0: [PerceivedObject("trash_can", "blue", None, seen, 0.0)]}
    decision, _ = episode.decide(here, perception(here, objects=ahead))
    assert (decision.action.kind is ActionKind.STOP) is stops, decision.thought


def test_a_route_is_planned_round_an_obstacle_from_the_moment_it_is_seen() -> None:
    # issue 24, item 4: the box dropped ahead is avoided on sight, not after the bump
    belief = FreeSpaceBelief()
    for k in range(4):
        belief.set_edge((0, k), (0, k + 1), True)  # the way ahead was seen free
    route = belief.plan((0, 0), {(0, 4)})
    assert route == [(0, 0), (0, 1), (0, 2), (0, 3), (0, 4)]
    # then a view sees a surface in the middle of the cell two steps ahead (1.0 m, +y)
    belief.observe_sight(0.0, 0.0, 0.0, ((0.0, 1.0),), 0.5)
    for k in (1, 2):  # the views' free distance blocks the step into it
        belief.set_edge((0, k), (0, k + 1), k < 1)
    state = MapState(current=0, heading=0.0, candidates=(), places=(), edges=(),
                     has_coordinates=True, has_topology=True, free_space=belief)
    assert not state.path_open(route)  # the old way is dropped at once ...
    fresh = state.route((0, 0), {(0, 4)})
    assert fresh is not None and (0, 2) not in fresh  # ... and the new one goes round
    assert path_to_follow(route, fresh, state) == tuple(fresh)



def test_a_thing_of_a_known_kind_is_not_read_as_another_by_its_words() -> None:
    """A red wall sign labelled "Fire exit" is no red door (val-path-013 stopped by one); a
    thing whose kind the perceiver could not name is still read by its words."""
    from dataclasses import replace

    from brainnav.grounding import lexical_grounder

    matcher = Matcher(lexical_grounder(), 1.2)
    door = parse("Walk to the red door.").subgoals[0].targets[0]
    here = Pose(0.0, 0.0, 0.0)
    sign = replace(_seen("wall_sign", 1.0, 1.0, "red"), label="Fire exit")
    assert matcher.ground(door, (sign,), here, here) is None
    unnamed = replace(_seen("fire_exit", 1.0, 1.0, "red"), label="red fire exit")
    assert matcher.ground(door, (unnamed,), here, here) == unnamed


@pytest.mark.slow  # an episode in the simulator
def test_near_enough_with_only_a_long_way_nearer_it_stops(tmp_path: Path) -> None:
    """The lab's grey can stands in a nook: 0.9 m from its remembered face, the one way
    nearer goes round the desk (11 steps). Within the success radius and no short way
    nearer, the rule brain stops there, instead of walking round the room and out of its
    budget (the issue's "go to the trash can")."""
    from brainnav import RunOptions
    from brainnav.run.runner import run_episode
    from brainnav.tasks.task import Task

    task = Task("grey-can", "lab", "targeted-search", "Go to the grey trash can.",
                ({"object": "trash-can-grey"},))
    options = RunOptions(agent="brainnav", width=160, height=120, out=tmp_path / "run",
                         seed=0, experience=False, reports=False)
    summary = run_episode(None, options, task=task)
    assert summary.success and summary.stopped
    assert summary.steps <= 15


def test_the_way_to_a_frontier_keeps_out_of_a_tight_cell_it_would_turn_in() -> None:
    belief = FreeSpaceBelief()
    belief.observe_ray((0, 0), 90, 0.55, 0.5)  # (1, 0): the nose at a wall, a turn collides
    belief.observe_ray((0, 0), 0, 2.3, 0.5)
    state = MapState(current=0, heading=0.0, candidates=(), places=(), edges=(),
                     has_coordinates=True, has_topology=True, free_space=belief)
    found = Frontier((1, 1), 12, ((0, 0), (1, 0), (1, 1)), view=40)
    assert _planned(found, state).path == ((0, 0), (0, 1), (1, 1))
    # a way that does not turn in one is kept as the search found it
    straight = Frontier((0, 2), 12, ((0, 0), (0, 1), (0, 2)), view=40)
    assert _planned(straight, state) is straight
