"""The rule parser of navigation instructions, and the vocabulary it grounds words with."""

from __future__ import annotations

import dataclasses
import itertools
import json
from pathlib import Path
from typing import Any

import pytest

from brainnav import ontology as vocab
from brainnav.errors import UsageError
from brainnav.language import ParsedInstruction, parse, parse_instruction
from brainnav.scene.library.objects import CATEGORIES, COLOURS
from brainnav.types import MacroAction, MotionCommand, Subgoal, SubgoalKind

F, B = MacroAction.FORWARD, MacroAction.BACKWARD
L, R = MacroAction.TURN_LEFT, MacroAction.TURN_RIGHT
AROUND, STOP = MacroAction.TURN_AROUND, MacroAction.STOP
REACH, BETWEEN = SubgoalKind.REACH, SubgoalKind.BETWEEN
FOLLOW, MOTIONS = SubgoalKind.FOLLOW, SubgoalKind.MOTIONS


def shape(goals: tuple[Subgoal, ...]) -> list[tuple]:
    """A compact, comparable summary: kind plus (category, colour, name, relation, near)."""
    out: list[tuple] = []
    for g in goals:
        if g.kind is MOTIONS:
            out.append((g.kind, g.commands(0.5)))
        else:
            out.append((g.kind, tuple((t.category, t.colour, t.name, t.relation, t.near)
                                      for t in g.targets)))
    return out


def reach(category: str, colour: str | None = None, name: str | None = None,
          relation: str | None = None, near: str | None = None) -> tuple:
    return (REACH, ((category, colour, name, relation, near),))


def target(category: str, colour: str | None = None) -> tuple:
    return (category, colour, None, None, None)


# ---------------------------------------------------------------- the paper's instructions
PAPER = [
    ("Find a blue trash can.", [reach("trash_can", "blue")]),
    ("Walk toward the table where the flowerpot is placed.",
     [reach("table", near="flowerpot")]),
    ("Walk to the cabinet on the left front side.", [reach("cabinet", relation="left_front")]),
    ("Move in between the box and the chair.",
     [(BETWEEN, (target("box"), target("chair")))]),
    ("Walk down the hallway to the blue trash bin, then look for a pot of green plants, and "
     "finally stop by the staircase.",
     [reach("trash_can", "blue"), reach("plant"), reach("staircase")]),
    ("First walk to the side of the window, then proceed to a chair.",
     [reach("window"), reach("chair")]),
    ("Proceed along the corridor, pass by a room, then turn right and enter the laboratory's "
     "main door.", [reach("door", name="main door")]),
    ("Follow these steps: move forward, move backward, turn left, turn right, and stop.",
     [(MOTIONS, (F, B, L, R, STOP))]),
    ("Turn left to avoid the obstacle in order to find the blue trash can.",
     [reach("trash_can", "blue")]),
    ("Find a person and follow them.", [(FOLLOW, (target("person"),))]),
    ("First move to the intersection at the center of the lab, then turn right to a row of "
     "chairs, and finally go to the door.",
     [reach("intersection"), reach("chair_row"), reach("door")]),
]


@pytest.mark.parametrize(("text", "expected"), PAPER, ids=[f"paper{i + 1}" for i in
                                                         range(len(PAPER))])
def test_paper_instructions(text: str, expected: list[tuple]) -> None:
    assert shape(parse_instruction(text)) == expected


def test_paper_hints() -> None:
    goals = parse_instruction(PAPER[4][0])
    assert goals[0].hints == ("corridor",)
    assert goals[1].hints == () and goals[2].hints == ()
    (door,) = parse_instruction(PAPER[6][0])
    assert door.hints == ("corridor", "pass_room", "turn_right")
    (can,) = parse_instruction(PAPER[8][0])
    assert can.hints == ("turn_left", "avoid_obstacle")
    case = parse_instruction(PAPER[10][0])
    assert [g.hints for g in case] == [(), ("turn_right",), ()]


def test_clause_and_noun_phrase_texts() -> None:
    goals = parse_instruction(PAPER[4][0])
    assert [g.text for g in goals] == [
        "Walk down the hallway to the blue trash bin", "look for a pot of green plants",
        "stop by the staircase"]
    assert [g.targets[0].text for g in goals] == [
        "the blue trash bin", "a pot of green plants", "the staircase"]
    (door,) = parse_instruction(PAPER[6][0])
    assert door.text == ("Proceed along the corridor, pass by a room, then turn right and enter "
                         "the laboratory's main door")
    assert door.targets[0].text == "the laboratory's main door"
    (table,) = parse_instruction(PAPER[1][0])
    assert table.targets[0].text == "the table where the flowerpot is placed"
    (cabinet,) = parse_instruction(PAPER[2][0])
    assert cabinet.targets[0].text == "the cabinet on the left front side"
    (steps,) = parse_instruction(PAPER[7][0])
    assert steps.text == "move forward, move backward, turn left, turn right, and stop"
    (person,) = parse_instruction(PAPER[9][0])
    assert person.text == "Find a person and follow them"
    # the original casing is kept
    (board,) = parse_instruction("GO TO THE WHITEBOARD")
    assert board.text == "GO TO THE WHITEBOARD" and board.targets[0].text == "THE WHITEBOARD"


# ----------------------------------------------------------------------------- paraphrases
PARAPHRASES = [
    # 1 blue trash can
    ("Please locate the blue bin", [reach("trash_can", "blue")]),
    ("could you find a blue garbage can?", [reach("trash_can", "blue")]),
    ("SEARCH FOR THE BLUE DUSTBIN", [reach("trash_can", "blue")]),
    ("look for the rubbish bin that is blue", [reach("trash_can", "blue")]),
    # 2 table with the flowerpot
    # a desk, which the rule brain's matcher takes to be a table where no desk has one on it
    ("Walk over to the desk that has a flower pot on it", [reach("desk", near="flowerpot")]),
    ("go to the table with the flowerpot on it", [reach("table", near="flowerpot")]),
    ("Approach the table that has a vase", [reach("table", near="flowerpot")]),
    # 3 cabinet on the left front
    ("Head to the cupboard at the front left", [reach("cabinet", relation="left_front")]),
    ("please go to the locker to the front-left", [reach("cabinet", relation="left_front")]),
    ("Navigate towards the filing cabinet on your front left side",
     [reach("cabinet", relation="left_front")]),
    # 4 between
    ("Go and stand between the chair and the box",
     [(BETWEEN, (target("chair"), target("box")))]),
    ("get between the box and the seat", [(BETWEEN, (target("box"), target("chair")))]),
    ("Could you move to the middle between the cardboard box and the stool",
     [(BETWEEN, (target("box"), target("chair")))]),
    # 5 three targets
    ("Go down the corridor to the blue trash can and then search for the potted plant. "
     "Finally stop at the stairs",
     [reach("trash_can", "blue"), reach("plant"), reach("staircase")]),
    ("walk along the hallway to the blue bin; next, find a pot of green plants; lastly go "
     "next to the stairway", [reach("trash_can", "blue"), reach("plant"), reach("staircase")]),
    # 6 window then chair
    ("Go to the window side first and then to a seat", [reach("window"), reach("chair")]),
    ("first, walk over to the window. After that, go to the chair",
     [reach("window"), reach("chair")]),
    # 7 the main door
    ("Go along the hallway, walk past a room, then turn right and go into the lab's main door",
     [reach("door", name="main door")]),
    ("head down the corridor and pass by the office, then make a right and enter the main "
     "entrance", [reach("door", name="main door")]),
    # 8 literal motions
    ("Move forward, then move backward, then turn left, turn right and halt",
     [(MOTIONS, (F, B, L, R, STOP))]),
    ("do the following: go forward, go backwards, turn to the left, turn to the right, stop",
     [(MOTIONS, (F, B, L, R, STOP))]),
    # 9 turn as a hint
    ("turn left to avoid the obstacle and find the blue trash bin",
     [reach("trash_can", "blue")]),
    ("Please turn left, avoid the obstacles, then look for the blue trash can",
     [reach("trash_can", "blue")]),
    # 10 follow
    ("Follow the person", [(FOLLOW, (target("person"),))]),
    ("find someone and then follow them", [(FOLLOW, (target("person"),))]),
    ("track that person", [(FOLLOW, (target("person"),))]),
    ("follow the man in red", [(FOLLOW, (target("person", "red"),))]),
    ("Look for the woman wearing a blue jacket and follow her",
     [(FOLLOW, (target("person", "blue"),))]),
    # case study
    ("Go to the center of the lab first, then turn right towards the line of chairs, and "
     "finally head to the doorway", [reach("intersection"), reach("chair_row"), reach("door")]),
    ("move to the crossing, then turn right to the chairs in a row, finally go to the door",
     [reach("intersection"), reach("chair_row"), reach("door")]),
]


@pytest.mark.parametrize(("text", "expected"), PARAPHRASES, ids=[t for t, _ in PARAPHRASES])
def test_paraphrases(text: str, expected: list[tuple]) -> None:
    assert shape(parse_instruction(text)) == expected


def test_paraphrase_hints() -> None:
    (door,) = parse_instruction(PARAPHRASES[17][0])
    assert door.hints == ("corridor", "pass_room", "turn_right")
    (can,) = parse_instruction(PARAPHRASES[21][0])
    assert can.hints == ("turn_left", "avoid_obstacle")
    (can,) = parse_instruction(PARAPHRASES[22][0])
    assert can.hints == ("turn_left", "avoid_obstacle")
    row = parse_instruction(PARAPHRASES[28][0])[1]
    assert row.hints == ("turn_right",)


# ------------------------------------------------------------------------------ motions
@pytest.mark.parametrize(("text", "motions"), [
    ("go forward two steps", (F, F)),
    ("take 3 steps forward", (F, F, F)),
    ("move forward 1 metre", (F, F)),  # two steps of 0.5 m
    ("turn around", (AROUND,)),
    ("step back", (B,)),
    ("reverse", (B,)),
    ("Turn left twice", (L, L)),
    ("make a U-turn and back up", (AROUND, B)),
    ("Move forward. Turn right. Stop.", (F, R, STOP)),
])
def test_motions(text: str, motions: tuple[MacroAction, ...]) -> None:
    (goal,) = parse_instruction(text)
    assert goal.kind is MOTIONS
    assert goal.commands(0.5) == motions


def test_motions_then_target_keeps_the_literal_part() -> None:
    goals = parse_instruction("Move forward, turn left, and find the chair")
    assert shape(goals) == [(MOTIONS, (F,)), reach("chair")]
    assert goals[1].hints == ("turn_left",)


def test_turn_inside_a_target_clause_is_a_hint() -> None:
    (goal,) = parse_instruction("turn right and enter the laboratory's main door")
    assert shape((goal,)) == [reach("door", name="main door")]
    assert goal.hints == ("turn_right",)
    (goal,) = parse_instruction("turn left down the hallway to the door")
    assert goal.hints == ("turn_left", "corridor")
    (goal,) = parse_instruction("then turn right to a row of chairs")
    assert goal.hints == ("turn_right",) and goal.targets[0].category == "chair_row"


def test_stop_after_reaching_adds_nothing() -> None:
    assert shape(parse_instruction("find the chair and stop")) == [reach("chair")]


def test_a_preamble_keeps_turns_literal() -> None:
    goals = parse_instruction("Follow these steps: turn left, then go to the door")
    assert shape(goals) == [(MOTIONS, (L,)), reach("door")]


def test_route_only_with_a_turn_is_a_motion() -> None:
    assert shape(parse_instruction("Turn left to avoid the obstacle.")) == [(MOTIONS, (L,))]


# ---------------------------------------------------------------------- targets in detail
@pytest.mark.parametrize(("text", "expected"), [
    ("go to the box behind you", reach("box", relation="back")),
    ("find the sofa in front of you", reach("sofa", relation="front")),
    ("the chair ahead", reach("chair", relation="front")),
    ("walk to the cabinet to your left", reach("cabinet", relation="left")),
    ("walk to the bookshelf on the right", reach("bookshelf", relation="right")),
    ("Head to the left cabinet", reach("cabinet", relation="left")),
    ("go to the cabinet on the right front side", reach("cabinet", relation="right_front")),
    ("walk to the light blue backpack", reach("backpack", "light_blue")),
    ("find the wooden table", reach("table", "wood")),
    ("find the gray bin", reach("trash_can", "grey")),
    ("go up the steps", reach("staircase")),
    ("go to the chair next to the staircase", reach("chair", near="staircase")),
    ("go to the exit", reach("door")),
    ("approach the couch", reach("sofa")),
    ("go to the rucksack", reach("backpack")),
    ("find a bookcase", reach("bookshelf")),
    ("stop by the board", reach("whiteboard")),
    ("go to the junction", reach("intersection")),
])
def test_targets(text: str, expected: tuple) -> None:
    assert shape(parse_instruction(text)) == [expected]


def test_route_phrases_become_hints() -> None:
    (goal,) = parse_instruction("Go past the sofa to the window")
    assert shape((goal,)) == [reach("window")] and goal.hints == ("pass_sofa",)
    (goal,) = parse_instruction("Enter the lab and find the sofa")
    assert goal.hints == ("enter_room",)
    (goal,) = parse_instruction("follow the corridor to the door")
    assert goal.kind is REACH and goal.hints == ("corridor",)
    (goal,) = parse_instruction("Find the door. Walk down the hallway on the way.")
    assert goal.hints == ("corridor",)


def test_follow_with_colour_from_the_find_clause() -> None:
    (goal,) = parse_instruction("Find a person in a red jacket and follow")
    assert goal.kind is FOLLOW and goal.targets[0].colour == "red"
    assert goal.describe() == "find and follow red person"


def test_several_objects_in_one_clause_are_visited_in_order() -> None:
    assert shape(parse_instruction("go to the chair and the table")) == [
        reach("chair"), reach("table")]


def test_parse_returns_a_parsed_instruction() -> None:
    parsed = parse(PAPER[4][0])
    assert isinstance(parsed, ParsedInstruction)
    assert parsed.text == PAPER[4][0]
    assert [t.category for t in parsed.targets] == ["trash_can", "plant", "staircase"]
    assert parsed.describe().startswith("1. go to blue trash can; 2. go to plant")


def test_parsing_is_deterministic() -> None:
    texts = [t for t, _ in PAPER + PARAPHRASES]  # how fast: benchmarks/scene_setup.py
    first = [parse_instruction(t) for t in texts]
    again = [parse_instruction(t) for t in texts]
    assert first == again


# ------------------------------------------------------------------------------- errors
@pytest.mark.parametrize("text", ["", "   ", "\n\t "])
def test_empty_instruction(text: str) -> None:
    with pytest.raises(UsageError, match="empty"):
        parse_instruction(text)


@pytest.mark.parametrize(("text", "word"), [
    ("Go to the moon", "moon"),
    ("Dance", "dance"),
    ("Find the chair, then go to the kitchen", "kitchen"),
])
def test_ungroundable_words(text: str, word: str) -> None:
    with pytest.raises(UsageError) as info:
        parse_instruction(text)
    message = str(info.value)
    assert f"'{word}'" in message
    # where to read what it understands, not the whole vocabulary (tests/test_refusal.py)
    assert "`brainnav vocabulary`" in message and len(message) < 250
    assert info.value.exit_code == 2


def test_nothing_to_act_on() -> None:
    with pytest.raises(UsageError, match="names no object"):
        parse_instruction("Please walk.")


def test_between_needs_two_objects() -> None:
    with pytest.raises(UsageError, match="between"):
        parse_instruction("go between them")
    with pytest.raises(UsageError, match="between"):
        parse_instruction("stand between the chair")


# --------------------------------------------------------------------------- vocabulary
def test_vocabulary_covers_exactly_the_simulator_categories() -> None:
    assert set(vocab.CATEGORY_SYNONYMS) == set(CATEGORIES)
    assert tuple(CATEGORIES) == vocab.CATEGORY_NAMES
    assert set(vocab.PHRASES.values()) <= set(CATEGORIES)
    assert {category for category, _ in vocab.NAMES.values()} <= set(CATEGORIES)
    assert set(vocab.COLOUR_WORDS.values()) <= set(COLOURS)


@pytest.mark.parametrize(("phrase", "category"), [
    ("trash can", "trash_can"), ("trash bins", "trash_can"), ("garbage can", "trash_can"),
    ("waste basket", "trash_can"), ("dustbin", "trash_can"), ("blue plastic bin", "trash_can"),
    ("row of chairs", "chair_row"), ("chairs in a row", "chair_row"), ("chairs", "chair"),
    ("line of chairs", "chair_row"), ("office chair", "chair"), ("stool", "chair"),
    ("desks", "desk"), ("flower pot", "flowerpot"), ("vase", "flowerpot"),
    ("potted flowers", "flowerpot"), ("pot of green plants", "plant"), ("greenery", "plant"),
    ("potted plant", "plant"), ("cupboard", "cabinet"), ("filing cabinet", "cabinet"),
    ("boxes", "box"), ("carton", "box"), ("cardboard box", "box"), ("doorway", "door"),
    ("entrance", "door"), ("stairs", "staircase"), ("the steps", "staircase"),
    ("people", "person"), ("men", "person"), ("pedestrian", "person"),
    ("crossroads", "intersection"), ("center of the lab", "intersection"),
    ("shelf", "bookshelf"), ("bookcase", "bookshelf"), ("bag", "backpack"),
    ("couch", "sofa"), ("board", "whiteboard"), ("main door", "door"),
    ("trash_can", "trash_can"), ("chair_row", "chair_row"), ("Blue-Plastic BIN", "trash_can"),
    ("table with a flowerpot", "table"), ("plant pot", "flowerpot"),
])
def test_category_of(phrase: str, category: str) -> None:
    assert vocab.category_of(phrase) == category


@pytest.mark.parametrize("phrase", ["", "moon", "these steps", "two steps", "kitchen"])
def test_category_of_unknown(phrase: str) -> None:
    assert vocab.category_of(phrase) is None


@pytest.mark.parametrize(("word", "colour"), [
    ("blue", "blue"), ("Gray", "grey"), ("grey", "grey"), ("light blue", "light_blue"),
    ("light-blue", "light_blue"), ("light_blue", "light_blue"), ("wooden", "wood"),
    ("brown", "brown"), ("dark gray", "dark_grey"), ("a big red box", "red"),
    ("purple", "purple"), ("chair", None), ("", None),
])
def test_colour_of(word: str, colour: str | None) -> None:
    assert vocab.colour_of(word) == colour


@pytest.mark.parametrize(("perceived", "wanted", "expected"), [
    ("chair_row", "chair", True),
    ("chair", "chair_row", False),
    ("blue plastic bin", "trash_can", True),
    ("office chair", "chair", True),
    ("row of chairs", "chair", True),
    ("flowerpot", "plant", True),  # the library counts a flowerpot as a plant
    ("trash_can", "trash can", True),
    ("table", "chair", False),
    ("moon rock", "box", False),
    ("box", "moon", False),
])
def test_matches_category(perceived: str, wanted: str, expected: bool) -> None:
    assert vocab.matches_category(perceived, wanted) is expected


def test_describe_category() -> None:
    assert vocab.describe_category("trash_can") == "trash can"
    assert vocab.describe_category("chair_row") == "row of chairs"
    assert vocab.describe_category("door") == "door"
    assert all(vocab.describe_category(c) for c in CATEGORIES)


def test_find_mentions_spans() -> None:
    text = "walk to the blue trash bin near the main door"
    found = vocab.find_mentions(text)
    assert [(text[m.start:m.end], m.category, m.name) for m in found] == [
        ("trash bin", "trash_can", None), ("main door", "door", "main door")]


def test_a_turn_at_a_landmark_is_made_on_arrival() -> None:
    goals = parse_instruction("turn right at the junction and go to the door")
    assert shape(goals) == [reach("intersection"), reach("door")]
    assert goals[0].hints == () and goals[1].hints == ("turn_right",)
    goals = parse_instruction("Turn left at the bookshelf")
    assert shape(goals) == [reach("bookshelf"), (MOTIONS, (L,))]


def test_follow_alone_and_after_another_target() -> None:
    (goal,) = parse_instruction("follow him")
    assert goal.kind is FOLLOW and goal.targets[0].category == "person"
    assert goal.targets[0].text == "him"
    goals = parse_instruction("go to the staircase; then follow the person in blue")
    assert shape(goals) == [reach("staircase"), (FOLLOW, (target("person", "blue"),))]


# ------------------------------------------------------------- distances in metres (issue 9)
def test_distances_are_kept_in_metres_and_become_steps_of_the_robot() -> None:
    (goal,) = parse_instruction("move forward 2 metres")
    assert goal.motions == (MotionCommand(F, 2.0),)
    assert goal.commands(0.25) == (F,) * 8  # a 0.25 m step: eight forwards
    assert goal.commands(0.5) == (F,) * 4
    assert goal.describe() == "do: forward 2 m"
    (goal,) = parse_instruction("Go back 1.5 m, then turn left")
    assert goal.commands(0.5) == (B, B, B, L) and goal.commands(0.3) == (B,) * 5 + (L,)
    # steps are the robot's own steps, whatever their length
    (goal,) = parse_instruction("take 3 steps forward")
    assert goal.commands(0.25) == (F, F, F) == goal.commands(0.5)


def test_a_distance_is_at_least_one_step_and_an_absurd_one_is_capped() -> None:
    (goal,) = parse_instruction("move forward 0.1 metres")
    assert goal.commands(0.5) == (F,)
    (goal,) = parse_instruction("drive forward 300 metres")
    assert goal.motions == (MotionCommand(F, 10.0),) and len(goal.commands(0.5)) == 20


def test_a_motion_command_needs_a_straight_move_for_a_distance() -> None:
    with pytest.raises(ValueError, match="distance"):
        MotionCommand(L, 1.0)
    with pytest.raises(ValueError, match="distance"):
        MotionCommand(F, 0.0)


# ------------------------------------------------------- nouns that cannot be grounded
@pytest.mark.parametrize(("text", "word"), [
    ("Go to the flux capacitor near the window", "flux capacitor"),
    ("Find the chair in the lounge, then go to the kitchen", "kitchen"),  # a room to go to
    ("walk to the skin cabinet", "skin"),  # a colour of the simulator, not a colour word
    ("go to the big capacitors by the door", "capacitors"),
    ("Find the blue trash can next to the flux capacitor", "flux capacitor"),
])
def test_a_target_clause_with_a_noun_it_cannot_ground_is_refused(text: str, word: str) -> None:
    with pytest.raises(UsageError) as info:
        parse_instruction(text)
    assert f"'{word}'" in str(info.value) and info.value.exit_code == 2


@pytest.mark.parametrize(("text", "expected"), [
    ("grab the chair", reach("chair")),  # an unknown verb is not a noun
    ("go to the door at the end of the corridor", reach("door")),
    ("walk to the big wooden table", reach("table", "wood")),
])
def test_words_that_are_not_ungrounded_nouns_still_parse(text: str, expected: tuple) -> None:
    assert shape(parse_instruction(text)) == [expected]


# ------------------------------------------------ every suite instruction reads as before
GOLDEN = json.loads((Path(__file__).parent / "data" / "instructions.json").read_text())


def _record(goals: tuple[Subgoal, ...]) -> list[list[Any]]:
    return [[g.kind.value, g.text, list(g.hints), [a.value for a in g.commands(0.5)],
             [[t.category, t.colour, t.name, t.relation, t.near, t.text] for t in g.targets]]
            for g in goals]


def test_suite_instructions_parse_exactly_as_before() -> None:
    """tests/data/instructions.json holds what the parser made of the built-in tasks, the
    paper suite, generated:10 and every colour x category of the generated templates before
    the parser moved to brainnav.language (recorded then, never regenerated since)."""
    changed = {text: _record(parse_instruction(text)) for text in GOLDEN}
    assert {t: r for t, r in changed.items() if r != GOLDEN[t]} == {}


#: The instructions of the built-in tasks, the paper suite and generated:10, with their ids and
#: categories (tools/suite_instructions.py writes it: building generated:10 takes minutes).
SUITE = json.loads((Path(__file__).parent / "data" / "suite_instructions.json").read_text(
    encoding="utf-8"))


def test_the_suite_instructions_cover_every_category_of_every_source() -> None:
    from brainnav.tasks.suites import paper_suite
    from brainnav.tasks.task import BUILTIN_TASKS
    from brainnav.tasks.task import PAPER_CATEGORIES as CATEGORIES

    sources = {row["source"] for row in SUITE}
    assert sources == {"builtin", "paper", "generated:10"}
    for source in sources:
        categories = [row["category"] for row in SUITE if row["source"] == source]
        assert set(categories) == set(CATEGORIES), source
    assert all(row["instruction"].strip() for row in SUITE)
    # the built-in and paper tasks cost nothing to list: the file must still hold them as
    # they are (a stale file is regenerated with tools/suite_instructions.py)
    live = [(t.id, t.category, t.instruction) for t in (*BUILTIN_TASKS, *paper_suite())]
    assert [(row["id"], row["category"], row["instruction"]) for row in SUITE
            if row["source"] in ("builtin", "paper")] == live


def test_every_suite_and_generated_instruction_parses() -> None:
    for row in SUITE:
        goals = parse_instruction(row["instruction"])
        if row["instruction"] in GOLDEN:
            assert _record(goals) == GOLDEN[row["instruction"]], row["id"]


@pytest.mark.parametrize("colour", [c for c in vocab.COLOURS if c != "skin"])
def test_generated_templates_read_alike_for_every_colour_and_category(colour: str) -> None:
    from brainnav.tasks.generate import NAMEABLE

    words = colour.replace("_", " ")
    for category in NAMEABLE:
        noun = f"{words} {category.replace('_', ' ')}"
        (found,) = parse_instruction(f"Find the {noun}.")
        (spec,) = found.targets
        (path,) = parse_instruction(f"Walk to the {noun} on the left front side.")
        assert path.targets == (dataclasses.replace(
            spec, relation="left_front", text=f"{spec.text} on the left front side"),)
        (avoid,) = parse_instruction(f"Avoid the obstacle and find the {noun}.")
        assert avoid.targets == (spec,) and avoid.hints == ("avoid_obstacle",)
        other = "door" if category != "door" else "window"
        first, second = parse_instruction(f"First walk to the {noun}, then go to the {other}.")
        assert first.targets == (spec,) and second.targets[0].category == other


def test_generated_literal_motions_for_every_sequence() -> None:
    said = {"move forward": F, "move backward": B, "turn left": L, "turn right": R}
    for length in (3, 4):
        for moves in itertools.product(said, repeat=length):
            (goal,) = parse_instruction(f"Follow these steps: {', '.join(moves)}, and stop.")
            assert goal.commands(0.5) == (*(said[m] for m in moves), STOP)
