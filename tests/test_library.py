"""The object library: every ontology kind is drawn, inside its size, in valid MuJoCo, where a
camera sees it; the kinds' words find them; scene labels reach the ground-truth perception."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("mujoco")

from brainnav import ontology
from brainnav.perception import GroundTruthPerceiver
from brainnav.perception.noise import NoisyPerceiver
from brainnav.scene.library.objects import CATEGORIES, COLOURS, build_prims
from brainnav.scene.library.text import GLYPHS, sign_text
from brainnav.scene.loader import load_scene_file
from brainnav.scene.schema import Room, SceneObject, SceneSpec, Start
from brainnav.scene.settings import SimConfig
from brainnav.sim._mujoco import mujoco
from brainnav.sim.object_sheet import showcase_scene
from brainnav.sim.world import SimWorld
from brainnav.types import Direction

#: Fittings (handles, frames, sills) may stick out of an object's size box by this much.
FITTINGS = 0.051
#: What rises above an object's height by design: a staircase's size is its flight of steps and
#: its hand rails stand above the top step; a pot plant's longest leaves reach past its crown.
ABOVE = {"staircase": 1.0, "plant": 0.1}
#: The kinds the paper's scenes were built from, before the library grew.
ORIGINAL = ("chair", "chair_row", "table", "trash_can", "plant", "flowerpot", "cabinet", "box",
            "window", "door", "staircase", "person", "intersection", "bookshelf", "backpack",
            "sofa", "whiteboard")


def test_every_ontology_kind_is_drawn_and_nothing_else() -> None:
    assert tuple(CATEGORIES) == ontology.CATEGORY_NAMES
    assert set(ontology.CATEGORY_SYNONYMS) == set(ontology.KINDS)
    assert ontology.CATEGORY_NAMES[:len(ORIGINAL)] == ORIGINAL
    assert len(CATEGORIES) >= 41  # the original 17 and at least 24 new ones


def test_broader_kinds_are_kinds_or_the_kinds_own_words() -> None:
    for kind in ontology.KINDS.values():
        for broader in kind.kind_of:
            assert (broader in ontology.KINDS
                    or broader in ontology.CATEGORY_SYNONYMS[kind.name]), (kind.name, broader)


@pytest.mark.parametrize("category", list(ontology.CATEGORY_SYNONYMS))
def test_each_kinds_words_name_that_kind(category: str) -> None:
    for word in (category.replace("_", " "), *ontology.CATEGORY_SYNONYMS[category]):
        assert ontology.category_of(word) == category, word
    assert ontology.KINDS[category].description


@pytest.mark.parametrize(("words", "kind"), [
    ("fire extinguisher", "fire_extinguisher"),
    ("the red fire extinguishers", "fire_extinguisher"),
    ("refrigerator", "fridge"),
    ("the water cooler", "water_dispenser"),
    ("EXIT sign", "wall_sign"),  # "exit" alone is a door
    ("photocopier", "copier"),
    ("microwave oven", "microwave"),
    ("the lift", "elevator"),
    ("a light blue bin", "trash_can"),  # a colour word never names a lamp
    ("the bike", "bicycle"),
    ("cacti", "cactus"),
    ("a fern", "tall_plant"),
    ("television", "tv"),
])
def test_synonyms_resolve(words: str, kind: str) -> None:
    assert ontology.category_of(words) == kind


@pytest.mark.parametrize(("kind", "broader"), [
    ("cactus", "plant"), ("tall_plant", "plant"), ("potted_tree", "plant"),
    ("copier", "printer"), ("desk_lamp", "lamp"), ("wall_sign", "sign"),
    ("wet_floor_sign", "sign"), ("desk", "table"),
])
def test_new_kinds_answer_to_their_broader_kinds(kind: str, broader: str) -> None:
    assert ontology.answers_to(kind, broader)
    assert ontology.matches_category(kind.replace("_", " "), broader)
    assert not ontology.answers_to(broader, kind)


def _all_kinds_scene() -> SceneSpec:
    """Every kind in its default size and colour, in a row, each 1.5 m past the last one."""
    objects, x = [], 0.0
    for name, kind in CATEGORIES.items():
        x += kind.size[0] / 2
        objects.append(SceneObject(id=name, category=name, x=x, y=2.0))
        x += kind.size[0] / 2 + 1.5
    return SceneSpec(name="every-kind", start=Start(x=0.0, y=0.0),
                     rooms=(Room(name="hall", x=-1.0, y=-1.0, width=x + 2.0, depth=5.0),),
                     objects=tuple(objects))


def _half_extent(shape: int, size: np.ndarray, rotation: np.ndarray) -> np.ndarray:
    """Exact half extents along the world axes of a turned primitive."""
    geom = mujoco.mjtGeom
    if shape == geom.mjGEOM_SPHERE:
        return np.full(3, size[0])
    if shape == geom.mjGEOM_BOX:
        return np.abs(rotation) @ size[:3]
    if shape == geom.mjGEOM_ELLIPSOID:
        return np.sqrt((rotation * size[:3]) ** 2 @ np.ones(3))
    axis = np.abs(rotation[:, 2])  # the local z axis in the world
    if shape == geom.mjGEOM_CAPSULE:
        return axis * size[1] + size[0]
    if shape == geom.mjGEOM_CYLINDER:
        return axis * size[1] + size[0] * np.sqrt(np.clip(1.0 - axis ** 2, 0.0, 1.0))
    raise AssertionError(f"unexpected geom type {shape}")


@pytest.mark.slow  # a MuJoCo world
def test_every_kind_compiles_and_stays_inside_its_size() -> None:
    """MuJoCo's own bounding boxes of each object's geoms lie inside its size box."""
    # the primitives themselves (merged meshes are built from them and lie inside them)
    config = SimConfig(width=32, height=24, merge_static=False)
    with SimWorld(_all_kinds_scene(), config) as world:
        model, data = world.model, world.data
        mujoco.mj_kinematics(model, data)
        for obj in world.layout.objects:
            kind = CATEGORIES[obj.category]
            w, d, h = obj.size
            y_lo, y_hi = (0.0, d) if kind.against_wall else (-d / 2, d / 2)
            body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, obj.id)
            geoms = [g for g in range(model.ngeom) if model.geom_bodyid[g] == body
                     and model.geom_group[g] == 0]
            assert 1 <= len(geoms) <= 60, (obj.category, len(geoms))  # modest: a CPU renders
            for geom in geoms:
                half = _half_extent(int(model.geom_type[geom]), model.geom_size[geom],
                                    data.geom_xmat[geom].reshape(3, 3))
                centre = data.geom_xpos[geom]
                lo = centre - half - np.array([obj.x, obj.y, 0.0])
                hi = centre + half - np.array([obj.x, obj.y, 0.0])
                top = h + ABOVE.get(obj.category, 0.0)
                assert lo[0] >= -w / 2 - FITTINGS and hi[0] <= w / 2 + FITTINGS, obj.category
                assert lo[1] >= y_lo - FITTINGS and hi[1] <= y_hi + FITTINGS, obj.category
                assert lo[2] >= -1e-6 and hi[2] <= top + FITTINGS, obj.category


def test_every_colour_builds_every_kind() -> None:
    for name, kind in CATEGORIES.items():
        for colour in ("white", "black", "glass"):
            prims = build_prims(name, kind.size, colour)
            assert all(len(p.rgba) == 4 and all(0.0 <= c <= 1.0 for c in p.rgba) for p in prims)
    assert set(COLOURS) == set(ontology.COLOURS)


@pytest.mark.slow  # a MuJoCo world
@pytest.mark.parametrize("category", [c for c in CATEGORIES if c not in ORIGINAL])
def test_a_camera_in_front_sees_each_new_kind(category: str) -> None:
    """Alone in a room, the object fills part of the front view and the truth lists it."""
    spec = showcase_scene(category, aspect=0.75)
    config = SimConfig(width=80, height=60, segmentation=True)
    with SimWorld(spec, config) as world:
        _, truth = world.capture_view(Direction.FRONT)
        shown = world.instance_names.index("shown")
    assert truth.segmentation is not None
    share = float(np.mean(truth.segmentation == shown))
    assert share > 0.002, f"{category} covers {share:.1%} of the view"
    assert [s.category for s in truth.objects] == [category]


LABELLED_SCENE = """\
name: labelled
start: {x: 0.0, y: 0.0, heading: 0}
rooms:
  - {name: hall, x: -2.0, y: -1.0, width: 4.0, depth: 5.0}
objects:
  - id: extinguisher
    category: fire_extinguisher
    x: -0.4
    y: 3.95
    heading: 180
    label: "  red fire extinguisher\\n by the lift "
    attributes: [metal, small, metal]
  - {id: plain, category: fire_extinguisher, x: 0.6, y: 3.95, heading: 180}
  - {id: tree, category: potted_tree, colour: dark_green, x: 1.4, y: 2.0}
"""


@pytest.mark.slow  # a MuJoCo world
def test_labels_and_attributes_reach_the_ground_truth_perception(tmp_path: Path) -> None:
    path = tmp_path / "labelled.yaml"
    path.write_text(LABELLED_SCENE)
    spec = load_scene_file(path)
    labelled = spec.objects[0]
    assert labelled.label == "red fire extinguisher by the lift"  # one line, trimmed
    assert labelled.attributes == ("metal", "small")
    with SimWorld(spec, SimConfig(width=64, height=48)) as world:
        observation = world.capture()
    sightings = {s.object_id: s for s in observation.truth.view(Direction.FRONT).objects}
    assert sightings["extinguisher"].label == "red fire extinguisher by the lift"
    assert sightings["extinguisher"].attributes == ("metal", "small")
    assert sightings["plain"].label is None and sightings["plain"].attributes == ()
    front = GroundTruthPerceiver().perceive(observation).view(Direction.FRONT)
    by_label = {o.label: o for o in front.objects}
    seen = by_label["red fire extinguisher by the lift"]
    assert seen.category == "fire_extinguisher" and seen.in_ontology
    assert seen.attributes == ("metal", "small")
    # without a label the kind's words with its colour stand in
    assert by_label["red fire extinguisher"].attributes == ()
    assert by_label["dark green potted tree"].category == "potted_tree"
    assert "red fire extinguisher by the lift" in front.description
    # the noise moves and drops objects (and adds phantoms, which have no label) but keeps
    # the labels of those it reports
    noisy = NoisyPerceiver(GroundTruthPerceiver(), level=0.5, seed=3).perceive(observation)
    kept = [o for v in noisy.views for o in v.objects if o.label]
    assert {o.label for o in kept} <= {o.label for v in front_all(observation) for o in v}
    assert any(o.label == "red fire extinguisher by the lift"
               and o.attributes == ("metal", "small") for o in kept)


def front_all(observation) -> list[tuple]:
    return [v.objects for v in GroundTruthPerceiver().perceive(observation).views]


def test_the_scene_docs_list_every_kind_and_show_the_contact_sheet() -> None:
    docs = Path(__file__).parents[1] / "docs"
    text = (docs / "scenes.md").read_text(encoding="utf-8")
    missing = [name for name in CATEGORIES if f"| `{name}` |" not in text]
    assert not missing, f"docs/scenes.md lacks a row for {missing}"
    assert "](images/library.png)" in text and (docs / "images" / "library.png").is_file()
    assert "`label`, `attributes`" in text


@pytest.mark.parametrize(("label", "text"), [
    ("EXIT sign", "EXIT"),
    ("green EXIT sign above the door", "EXIT"),  # colours and places are not its words
    ("Room 3.14 sign", "ROOM 3.14"),
    ('a sign saying "Lab 2"', "LAB 2"),
    ("sign reading Toilets", "TOILETS"),
    ("Emergency exit sign", "EMERGENCY EXIT"),
    ("Conference room B west wing sign", "CONFERENCE"),  # cut at a word to fit
    ("a big blue sign", None),
    (None, None),
])
def test_what_a_sign_reads_comes_from_its_label(label: str | None, text: str | None) -> None:
    assert sign_text(label) == text


@pytest.mark.slow  # a MuJoCo world
def test_a_labelled_sign_carries_its_letters_in_the_scene() -> None:
    """The label's words are drawn on the sign (a stroke per line of each letter), inside it."""
    def strokes(word: str) -> int:
        return sum(len(GLYPHS[c]) for c in word)

    for kind in ("sign", "wall_sign"):
        size, colour = CATEGORIES[kind].size, CATEGORIES[kind].colour
        plain = build_prims(kind, size, colour)
        exit_sign = build_prims(kind, size, colour, label="EXIT sign")
        assert len(exit_sign) != len(plain)
        letters = [p for p in exit_sign if p.shape == "box" and p.size[1] == 0.002]
        assert len(letters) >= strokes("EXIT")
        w = size[0]
        for p in letters:  # each stroke is turned about y only
            turn = np.radians(p.euler[1])
            reach = abs(np.cos(turn)) * p.size[0] + abs(np.sin(turn)) * p.size[2]
            assert abs(p.pos[0]) + reach <= w / 2, (kind, p)
    spec = showcase_scene("wall_sign", label="Room 3.14 sign")
    assert spec.objects[0].label == "Room 3.14 sign"
    with SimWorld(spec, SimConfig(width=32, height=24)) as world:
        body = mujoco.mj_name2id(world.model, mujoco.mjtObj.mjOBJ_BODY, "shown")
        geoms = int(np.sum(world.model.geom_bodyid == body))
    assert geoms >= strokes("ROOM3.14") + 3
