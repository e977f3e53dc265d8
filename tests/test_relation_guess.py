"""The best guess as the budget runs out (issue 23): a target placed by a relation that the
views cannot confirm yet ("the chair in front of the plant", no plant seen) is headed for, and
said to be a guess, once the steps left come down to those to it; never one the words rule
out, one another room holds, or one already judged against every landmark named."""

from __future__ import annotations

from dataclasses import replace

import pytest

from brainnav.decision.rule_match import Matcher
from brainnav.language import parse
from brainnav.memory import RememberedObject
from brainnav.types import ActionKind, PerceivedObject, Pose, TargetSpec
from test_rule import Episode, perception

HERE = Pose(0.0, 0.0, 0.0)


def _target(text: str) -> TargetSpec:
    (subgoal,) = parse(text).subgoals
    return subgoal.targets[0]


def _obj(category: str, x: float, y: float, colour: str | None = None,
         room: str | None = None) -> RememberedObject:
    return RememberedObject(category, colour, None, (x, y), 0, 0.0, None, 0, room=room)


def _guess(text: str, *objects: RememberedObject) -> RememberedObject | None:
    return Matcher(None, 1.2).best_guess(_target(text), objects, HERE, HERE)


def test_a_target_no_relation_places_is_never_guessed() -> None:
    chair = _obj("chair", 1.0, 1.0)
    assert _guess("go to the chair", chair) is None
    assert _guess("go to the second chair on the left", chair) is None


def test_with_the_landmark_unseen_the_nearest_of_the_kind_is_the_guess() -> None:
    near, far = _obj("chair", 0.0, 1.0), _obj("chair", 0.0, 4.0)
    assert _guess("go to the chair in front of the plant", far, near) is near
    # never a thing of another colour or kind
    assert _guess("go to the red chair in front of the plant", near) is None
    assert _guess("go to the table in front of the plant", near) is None


def test_what_the_words_exclude_is_never_the_guess() -> None:
    red, blue = _obj("chair", 0.0, 1.0, "red"), _obj("chair", 0.0, 4.0, "blue")
    assert _guess("go to the chair in front of the plant that is not red", red, blue) is blue
    assert _guess("go to the chair in front of the plant that is not red", red) is None


def test_between_with_one_landmark_seen_the_one_nearest_it() -> None:
    cabinet = _obj("cabinet", 5.0, 5.0)
    by_it, away = _obj("door", 4.0, 5.0), _obj("door", 0.0, 1.0)
    assert _guess("go to the door between the cabinet and the plant", away, by_it,
                  cabinet) is by_it


def test_a_relation_judged_against_every_landmark_named_is_unmet_not_guessed() -> None:
    window, chair = _obj("window", 6.0, 0.0), _obj("chair", 0.0, 1.0)
    # the window is seen and no chair stands by it: the one meant is elsewhere
    assert _guess("go to the chair closest to the window", chair, window) is None
    assert _guess("go to the chair in front of the window", chair, window) is None
    # but one chair seen is the farthest so far, the only one to go by
    assert _guess("go to the chair farthest from the window", chair, window) is chair


def test_a_thing_seen_in_another_room_is_no_guess() -> None:
    lab = _obj("cabinet", 1.0, 1.0, room="laboratory")
    unknown = _obj("cabinet", 3.0, 1.0)
    assert _guess("go to the cabinet in the storage room", lab, unknown) is unknown
    assert _guess("go to the cabinet in the storage room", lab) is None


def _chair_ahead(distance: float) -> dict[int, list[PerceivedObject]]:
    return {0: [PerceivedObject("chair", "yellow", None, distance, 0.0)]}


def test_with_steps_to_spare_the_search_goes_on_for_the_landmark() -> None:
    episode = Episode("Go to the chair in front of the plant.")
    decision, _ = episode.decide(HERE, perception(HERE, objects=_chair_ahead(2.0)))
    assert "have not seen the chair in front of the plant" in decision.thought
    assert "guess" not in decision.thought


def test_as_the_budget_runs_out_the_guess_is_headed_for_and_said() -> None:
    episode = Episode("Go to the chair in front of the plant.")
    episode.step = 20  # 5 steps left of 25: the chair is 4 away, the search would end short
    decision, state = episode.decide(HERE, perception(HERE, objects=_chair_ahead(2.0)))
    assert decision.action.kind is ActionKind.MOVE
    assert decision.action.place == state.candidates[0].place
    assert "best guess: the yellow chair" in decision.thought
    assert "5 steps are left" in decision.thought
    # still a guess on the way (said once), and said so at the stop
    pose = Pose(0.0, 1.5, 0.0)
    decision, _ = episode.decide(pose, perception(pose, objects=_chair_ahead(0.5)))
    assert decision.action.kind is ActionKind.STOP
    assert "done, by my best guess: go to chair in front of the plant" in decision.thought
    assert decision.thought.count("steps are left") == 0


@pytest.mark.parametrize(("share", "guessed"), [(0.5, False), (1.0, True)])
def test_a_guess_that_takes_the_steps_left_waits_for_the_budgets_last_half(
        share: float, guessed: bool) -> None:
    episode = Episode("Go to the chair in front of the plant.")
    episode.center.settings = replace(episode.center.settings, guess_share=share)
    episode.step = 5  # 20 left, about all of them to the chair: the search still has time
    far = _chair_ahead(9.5)
    decision, _ = episode.decide(HERE, perception(HERE, objects=far, free=10.0))
    assert ("best guess" in decision.thought) is guessed
