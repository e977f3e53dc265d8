from __future__ import annotations

import copy
import os

import pytest

os.environ.setdefault("MUJOCO_GL", "egl")

from brainnav.sim.schema import SceneSpec

BOX_ROOM = {
    "name": "box-room",
    "description": "a 4 x 4 m room with a box and a blue trash can",
    "start": {"x": 0.0, "y": 0.0, "heading": 0},
    "rooms": [{"name": "room", "x": -2.0, "y": -2.0, "width": 4.0, "depth": 4.0,
               "doors": [{"side": "east", "offset": 2.0, "width": 1.0}]}],
    "objects": [
        {"id": "box", "category": "box", "x": 0.0, "y": 1.2},
        {"id": "bin", "category": "trash_can", "colour": "blue", "x": 0.6, "y": -1.3},
        {"id": "chair", "category": "chair", "colour": "red", "x": -1.3, "y": -1.2,
         "heading": 90},
    ],
}


@pytest.fixture
def box_room_data() -> dict:
    return copy.deepcopy(BOX_ROOM)


@pytest.fixture
def box_room() -> SceneSpec:
    return SceneSpec.model_validate(BOX_ROOM)
