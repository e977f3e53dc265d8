from __future__ import annotations

from pathlib import Path

import pytest

from brainnav.errors import ConfigError
from brainnav.memory import ExperienceStore, Memory
from brainnav.types import Direction, MacroAction, PerceivedObject, Perception, Pose, ViewPerception


def _recalled(memory: Memory, category: str, colour: str | None = None) -> list:
    """The credible objects of a kind that memory recalls (what a decision centre sees)."""
    return [o for o in memory.recall(0).objects
            if o.category == category and (colour is None or o.colour == colour)]


def _views(objects_front: tuple[PerceivedObject, ...] = ()) -> Perception:
    return Perception(tuple(ViewPerception(Direction(i), 90.0 * i,
                                           objects_front if i == 0 else (), True, 3.0)
                            for i in range(4)))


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
