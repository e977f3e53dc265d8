from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import pytest

from brainnav.errors import ConfigError
from brainnav.memory import ExperienceStore, Memory
from brainnav.types import Direction, MacroAction, PerceivedObject, Perception, Pose, ViewPerception


def _recalled(memory: Memory, category: str, colour: str | None = None) -> list:
    """The credible objects of a kind that memory recalls (what a decision center sees)."""
    return [o for o in memory.recall(0).objects
            if o.category == category and (colour is None or o.colour == colour)]


def _views(objects_front: tuple[PerceivedObject, ...] = ()) -> Perception:
    return Perception(tuple(ViewPerception(Direction(i), 90.0 * i,
                                           objects_front if i == 0 else (), True, 3.0)
                            for i in range(4)))


def test_a_thing_hidden_off_the_views_centre_is_no_phantom() -> None:
    """The view's centre sees 3 m clear, but its sight ray towards the door, 15 degrees right,
    ends 0.8 m out at a pillar: the door is hidden there, not missing, so it stays credible
    (the door forgotten from one place and seen from the next had the robot go back and forth
    for 20 steps: gen50000-multi-target-004). Without sight rays the centre's free distance
    is all memory has, and the door counts as missed."""
    door = PerceivedObject("door", "wood", None, 2.5, 15.0)
    rays = tuple((float(b), 0.8 if 10 <= b <= 20 else 3.0) for b in range(-35, 36, 5))

    def looks(sight: tuple[tuple[float, float], ...]) -> Perception:
        return Perception(tuple(ViewPerception(Direction(i), 90.0 * i, (), True, 3.0,
                                               sight=sight) for i in range(4)))

    for sight, kept in ((rays, True), ((), False)):
        memory = Memory()
        memory.observe(0, 0, Pose(0, 0, 0), _views((door,)))
        memory.observe(1, 0, Pose(0, 0, 0), looks(sight))
        assert bool(_recalled(memory, "door")) is kept


def test_recall_knows_what_was_seen_where_and_the_path() -> None:
    memory = Memory()
    bin_ = PerceivedObject("trash_can", "blue", None, 2.0, 0.0)
    memory.observe(0, 0, Pose(0, 0, 0), _views((bin_,)))
    memory.record(0, 0, (MacroAction.TURN_RIGHT, MacroAction.FORWARD), False)
    # from (2, 0) the bin lies 45 degrees off every view's centre: not expected in view
    memory.observe(1, 2, Pose(2.0, 0, 90), _views())
    recall = memory.recall(2)
    assert recall.path == (0, 2)
    found = _recalled(memory, "trash_can", "blue")
    assert len(found) == 1 and found[0].position == pytest.approx((0.0, 2.0))
    assert found[0].place == 0
    assert "Path so far: Place 0 2" in recall.text
    assert "step 0: turn_right, forward" in recall.text
    # seeing the same bin again from elsewhere updates it rather than adding a second one
    memory.observe(2, 3, Pose(0, 1, 0), _views((PerceivedObject("trash_can", "blue", None,
                                                                1.02, 0.0),)))
    (again,) = _recalled(memory, "trash_can")
    assert again.times_seen == 2


def test_a_phantom_fades_when_it_is_not_where_it_should_be() -> None:
    memory = Memory()
    phantom = PerceivedObject("trash_can", "blue", None, 2.0, 0.0)
    memory.observe(0, 0, Pose(0, 0, 0), _views((phantom,)))
    assert len(_recalled(memory, "trash_can")) == 1  # seen once, not yet contradicted
    # one step closer, looking straight at where it was: nothing there
    memory.observe(1, 1, Pose(0, 0.5, 0), _views())
    assert _recalled(memory, "trash_can") == [] and memory.recall(1).objects == ()
    # a real object seen again and again survives a look that misses it
    real = PerceivedObject("box", None, None, 2.0, 0.0)
    memory.observe(2, 1, Pose(0, 0.5, 0), _views((real,)))
    memory.observe(3, 1, Pose(0, 0.5, 0), _views((real,)))
    memory.observe(4, 1, Pose(0, 0.5, 0), _views())
    assert len(_recalled(memory, "box")) == 1


def test_positions_average_sightings_weighted_by_nearness() -> None:
    memory = Memory()
    memory.observe(0, 0, Pose(0, 0, 0), _views((PerceivedObject("box", None, None, 4.0, 0.0),)))
    memory.observe(1, 1, Pose(0, 3.0, 0), _views((PerceivedObject("box", None, None, 0.8,
                                                                 0.0),)))
    box = _recalled(memory, "box")[0]
    # the far sighting said y = 4.0, the near one y = 3.8: the near one weighs 25 times more
    assert box.position[1] == pytest.approx((4.0 / 16 + 3.8 / 0.64) / (1 / 16 + 1 / 0.64))


def test_without_memory_nothing_is_kept() -> None:
    memory = Memory(enabled=False)
    memory.observe(0, 0, Pose(0, 0, 0), _views((PerceivedObject("box", None, None, 1.0),)))
    memory.record(0, 0, (MacroAction.FORWARD,), False)
    memory.observe(1, 1, Pose(0, 0.5, 0), _views())
    assert _recalled(memory, "box") == [] and memory.recall(1).path == (1,)


def test_experience_store_round_trip(tmp_path: Path) -> None:
    store = ExperienceStore(tmp_path / "mem.sqlite")
    start = Pose(0.0, 0.2, 0.0)
    assert store.lookup("Find a blue trash can.", "sim:lab:x", start, 0.5) is None
    store.store("Find a blue trash can.", "sim:lab:x", start, 0.5, [(0, 0), (0, 1)], 0.0)
    # case, spaces and end punctuation do not matter; environment and start do
    found = store.lookup("  find a BLUE trash can ", "sim:lab:x", Pose(0.01, 0.21, 1.0), 0.5)
    assert found is not None and found.cells == ((0, 0), (0, 1))
    assert store.lookup("Find a blue trash can.", "sim:corridor:y", start, 0.5) is None
    assert store.lookup("Find a blue trash can.", "sim:lab:x", Pose(1, 0, 0), 0.5) is None
    assert store.lookup("Find a blue trash can.", "sim:lab:x", start, 0.4) is None
    store.mark_used(found)
    assert store.all()[0].uses == 1
    assert store.clear() == 1 and store.all() == []


def test_unopenable_store_is_a_config_error(tmp_path: Path) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    with pytest.raises(ConfigError, match="cannot open the experience memory"):
        ExperienceStore(blocker / "mem.sqlite")


def test_the_experience_key_is_the_normalised_text_not_a_parse() -> None:
    from brainnav.memory.experience import instruction_key

    assert instruction_key("  Find a BLUE   trash can. ") == "find a blue trash can"
    # two texts the rule parser reads alike are two experiences; any text is a key
    assert instruction_key("Find a blue bin") != instruction_key("Find a blue trash can")
    assert instruction_key("Find the fire extinguisher!") == "find the fire extinguisher"


# ------------------------------------------------------------- stored trajectories
def _walked(places: list[int], subgoal: int, literal: tuple[MacroAction, ...] | None = None
            ) -> list:
    from brainnav.agent.replay import WalkedStep

    return [WalkedStep((p,), subgoal, literal) for p in places]


def _cell(place: int) -> tuple[int, int]:
    return (place, 0)


def test_a_stored_trajectory_keeps_the_place_each_subgoal_was_reached() -> None:
    from brainnav.agent.replay import WalkedStep, legs_of
    from brainnav.memory.experience import Leg, path_of

    # the README's case: the window is reached at 24 (the decision there moves on to the
    # chair), then the robot comes back through 21; a loop-free path would skip 24
    steps = [*_walked([1, 5, 21, 24], 0), *_walked([24, 21, 25], 1),
             WalkedStep((30,), 1, ())]
    legs = legs_of(steps, 30, _cell)
    assert legs == [Leg(((1, 0), (5, 0), (21, 0), (24, 0))),
                    Leg(((24, 0), (21, 0), (25, 0), (30, 0)))]
    assert (24, 0) in path_of(legs)
    # loops are still removed inside a leg
    looped = legs_of([*_walked([1, 2, 3, 2, 4], 0), WalkedStep((5,), 0, ())], 5, _cell)
    assert looped == [Leg(((1, 0), (2, 0), (4, 0), (5, 0)))]
    # a backtracking step's intermediate places are part of the path
    back = legs_of([WalkedStep((1, 2, 3), 0, None), WalkedStep((4,), 0, ())], 4, _cell)
    assert back == [Leg(((1, 0), (2, 0), (3, 0), (4, 0)))]
    # a place off the grid: nothing to store
    assert legs_of(steps, 30, lambda p: None if p == 25 else _cell(p)) is None


def test_literal_motions_are_stored_as_commands() -> None:
    from brainnav.agent.replay import WalkedStep, legs_of
    from brainnav.memory.experience import Leg

    f, b, left = MacroAction.FORWARD, MacroAction.BACKWARD, MacroAction.TURN_LEFT
    steps = [*_walked([1, 2], 0), WalkedStep((3,), 1, (f,)), WalkedStep((4,), 1, (b,)),
             WalkedStep((3,), 1, (left,)), WalkedStep((3,), 1, ())]
    legs = legs_of(steps, 3, _cell)
    assert legs == [Leg(((1, 0), (2, 0), (3, 0))), Leg(((3, 0), (3, 0)), (f, b, left))]
    assert [leg.moves for leg in legs] == [2, 3]
    # a leg of moves with one literal turn among them is walked as places
    mixed = legs_of([*_walked([1], 0), WalkedStep((2,), 0, (left,)), *_walked([2, 3], 0)],
                    4, _cell)
    assert mixed == [Leg(((1, 0), (2, 0), (3, 0), (4, 0)))]


def test_experience_legs_round_trip(tmp_path: Path) -> None:
    from brainnav.memory.experience import Leg

    store = ExperienceStore(tmp_path / "mem.sqlite")
    legs = (Leg(((0, 0), (0, 1), (0, 2))), Leg(((0, 2), (0, 2)), (MacroAction.TURN_LEFT,)),
            Leg(((0, 2), (1, 2))))
    store.store("Go, turn, go.", "env", None, 0.5, None, 90.0, legs)
    found = store.lookup("go, turn, go", "env", None, 0.5)
    assert found is not None and found.legs == legs
    assert found.cells == ((0, 0), (0, 1), (0, 2), (1, 2)) and found.moves == 4
    store.close()


def test_an_experience_stored_before_legs_is_not_replayed(tmp_path: Path) -> None:
    import sqlite3

    path = tmp_path / "old.sqlite"
    db = sqlite3.connect(path)  # the schema before legs were kept, with one loop-free path
    db.execute("CREATE TABLE experiences (id INTEGER PRIMARY KEY, instruction TEXT NOT NULL, "
               "instruction_key TEXT NOT NULL, environment TEXT NOT NULL, start_key TEXT NOT "
               "NULL, step_length REAL NOT NULL, cells TEXT NOT NULL, final_heading REAL NOT "
               "NULL, created_at TEXT NOT NULL, uses INTEGER NOT NULL DEFAULT 0, "
               "UNIQUE (instruction_key, environment, start_key))")
    db.execute("INSERT INTO experiences (instruction, instruction_key, environment, start_key, "
               "step_length, cells, final_heading, created_at) VALUES ('Find a chair.', "
               "'find a chair', 'env', '-', 0.5, '[[0, 0], [0, 1]]', 0.0, 'then')")
    db.commit()
    db.close()
    store = ExperienceStore(path)
    old = store.all()
    assert len(old) == 1 and old[0].legs == () and old[0].moves == 1  # listed
    assert store.lookup("Find a chair.", "env", None, 0.5) is None  # not offered
    store.store("Find a chair.", "env", None, 0.5, [(0, 0), (1, 0)], 0.0)  # a new success
    found = store.lookup("Find a chair.", "env", None, 0.5)
    assert found is not None and found.cells == ((0, 0), (1, 0))
    # the old row stays listed beside it (it predates the config key: never offered)
    assert len(store.all()) == 2
    store.close()


def test_memory_keeps_the_perceivers_label_and_attributes() -> None:
    memory = Memory()
    seen = PerceivedObject("fire_extinguisher", "red", None, 2.0, 0.0,
                           label="red fire extinguisher", attributes=("metal", "small"))
    memory.observe(0, 0, Pose(0, 0, 0), _views((seen,)))
    (kept,) = memory.recall(0).objects
    assert (kept.label, kept.attributes) == ("red fire extinguisher", ("metal", "small"))
    assert kept.describe().startswith("red fire extinguisher at (")
    # without a label the description is colour and category, as before
    memory.observe(1, 0, Pose(0, 0, 0), _views((PerceivedObject("trash_can", "blue", None,
                                                                2.0, 0.0),)))
    unlabelled = [o for o in memory.recall(0).objects if o.category == "trash_can"]
    assert unlabelled[0].label == "" and unlabelled[0].describe().startswith("blue trash can")


def _seen(memory: Memory, *objects: PerceivedObject) -> None:
    memory.observe(0, 0, Pose(0, 0, 0), _views(objects))


def test_recall_like_finds_what_was_seen_by_its_words() -> None:
    from brainnav.grounding import lexical_grounder

    memory = Memory()
    _seen(memory,
          PerceivedObject("trash_can", "blue", None, 2.0, -10.0, label="blue plastic bin"),
          PerceivedObject("fire_extinguisher", "red", None, 3.0, 10.0,
                          label="red fire extinguisher"),
          PerceivedObject("chair", None, None, 1.5, 0.0))
    grounder = lexical_grounder()
    (hit,) = memory.recall_like("a rubbish bin", grounder)  # the lexicon: a bin is a trash can
    assert hit[0].label == "blue plastic bin" and hit[1] >= 0.95
    # words no lexicon has: spelling finds them, and the score comes along
    found = memory.recall_like("fire extinguishr", grounder)
    assert [o.label for o, _ in found] == ["red fire extinguisher"]
    assert memory.recall_like("a red bin", grounder) == []  # the bin seen was blue
    assert memory.recall_like("refrigerator", grounder) == []
    assert memory.recall_like("", grounder) == []
    assert Memory().recall_like("a bin", grounder) == []


def test_recall_like_by_meaning_with_an_embedder() -> None:
    import numpy as np

    from brainnav.grounding import Grounder

    axes = {"extinguisher": 0, "fire": 0, "hose": 0, "chair": 1, "seat": 1}

    class Synonyms:
        """Words on one axis each; "extinguisher" and "fire" share the axis of safety kit."""

        name, dimension = "synonyms", 3

        def embed(self, texts: Sequence[str]) -> np.ndarray:
            out = np.full((len(texts), 3), 0.05, dtype=np.float32)
            for row, text in enumerate(texts):
                for word in text.lower().split():
                    out[row, axes.get(word, 2)] += 1.0
            return out / np.linalg.norm(out, axis=1, keepdims=True)

    memory = Memory()
    _seen(memory, PerceivedObject("fire_extinguisher", "red", None, 3.0, 10.0,
                                  label="red extinguisher"),
          PerceivedObject("chair", None, None, 1.5, 0.0))
    found = memory.recall_like("fire hose", Grounder(Synonyms()), limit=3)
    assert [o.category for o, _ in found] == ["fire_extinguisher"]
    assert found[0][1] > 0.5


def test_recall_like_lists_every_close_candidate_up_to_the_limit() -> None:
    from brainnav.grounding import lexical_grounder

    memory = Memory()
    _seen(memory, *(PerceivedObject("chair", colour, None, 2.0, bearing)
                    for colour, bearing in (("red", -15.0), ("blue", 0.0), ("green", 15.0))))
    found = memory.recall_like("a chair", lexical_grounder())
    assert sorted(o.colour for o, _ in found) == ["blue", "green", "red"]
    assert len(memory.recall_like("a chair", lexical_grounder(), limit=2)) == 2
    (blue,) = memory.recall_like("the blue chair", lexical_grounder())
    assert blue[0].colour == "blue"
