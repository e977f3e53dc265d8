from __future__ import annotations

import pytest

from brainnav.perception import BlindPerceiver, GroundTruthPerceiver
from brainnav.sim.config import SimConfig
from brainnav.sim.world import SimWorld
from brainnav.types import Direction


def test_ground_truth_perceiver_reports_what_the_views_show(box_room) -> None:
    with SimWorld(box_room, SimConfig(width=64, height=48)) as world:
        perception = GroundTruthPerceiver(step_length=0.5).perceive(world.capture())
    front = perception.view(Direction.FRONT)
    box = next(o for o in front.objects if o.category == "box")
    assert box.distance == pytest.approx(1.0, abs=0.01) and abs(box.bearing) < 1
    assert front.walkable and front.free_distance == pytest.approx(0.84, abs=0.02)
    assert "box 1.0 m straight ahead" in front.description
    assert not hasattr(box, "object_id")  # a vision model cannot give simulator ids
    back = perception.view(Direction.BACK)
    assert any(o.category == "trash_can" and o.colour == "blue" for o in back.objects)
    assert [v.heading for v in perception.views] == [0, 90, 180, 270]


def test_walkable_needs_a_whole_step(box_room_data) -> None:
    from brainnav.sim.schema import SceneSpec

    box_room_data["objects"] = [{"id": "near", "category": "box", "x": 0.0, "y": 0.55}]
    with SimWorld(SceneSpec.model_validate(box_room_data), SimConfig(width=32, height=24)) as w:
        front = GroundTruthPerceiver(0.5).perceive(w.capture()).view(Direction.FRONT)
    assert front.free_distance < 0.5 and not front.walkable
    assert "blocked at" in front.description


def test_blind_perceiver_sees_nothing(box_room) -> None:
    with SimWorld(box_room, SimConfig(width=32, height=24)) as world:
        perception = BlindPerceiver(0.5).perceive(world.capture())
    assert all(v.objects == () and v.walkable for v in perception.views)
