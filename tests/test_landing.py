"""An obstacle dropped ahead of the robot lands in its way, never sealing a room
(brainnav.scene.landing), and the simulator and the oracle's lattice agree where."""

from __future__ import annotations

import pytest

from brainnav.scene.landing import ObstacleLanding, distances_to_try
from brainnav.scene.layout import place_object, resolve
from brainnav.scene.schema import SceneObject, SceneSpec
from brainnav.tasks.lattice import Lattice
from brainnav.types import Pose

BOX = SceneObject(id="event-box", category="box", colour="brown", size=(0.5, 0.4, 0.5),
                  x=0.0, y=0.0)


def _layout(box_room_data: dict) -> SceneSpec:
    box_room_data["dynamic_obstacles"] = [{"id": "event-box", "category": "box",
                                           "size": [0.5, 0.4, 0.5], "ahead": 1.0,
                                           "trigger": {"step": 2}}]
    return SceneSpec.model_validate(box_room_data)


def test_distances_start_with_the_asked_one_and_never_land_on_the_robot() -> None:
    assert distances_to_try(1.0) == [1.0, 1.25, 0.75, 1.5, 1.75, 2.0]
    assert min(distances_to_try(0.6)) == 0.6


def test_in_the_open_it_lands_as_asked(box_room_data: dict) -> None:
    layout = resolve(_layout(box_room_data))
    landed = ObstacleLanding(layout).pose(place_object(BOX, 0, dynamic=True), 1.0,
                                          Pose(-1.0, 0.0, 90.0))
    assert (landed.x, landed.y) == pytest.approx((0.0, 0.0), abs=1e-9)
    assert landed.heading % 360 == pytest.approx(270.0)  # facing the robot


def test_it_does_not_seal_the_rooms_one_door(box_room_data: dict) -> None:
    """The box room's one door (east wall, 1 m wide) is 1 m ahead: the box there would leave
    0.25 m either side, too little for the robot, so it lands beyond the doorway."""
    layout = resolve(_layout(box_room_data))
    landing = ObstacleLanding(layout)
    body = place_object(BOX, 0, dynamic=True)
    robot = Pose(1.0, 0.0, 90.0)  # facing east, the door
    in_the_doorway = Pose(2.0, 0.0, 270.0)
    assert not landing.fits(body, in_the_doorway, robot)
    landed = landing.pose(body, 1.0, robot)
    assert landed.x > 2.3 and landed.y == pytest.approx(0.0, abs=1e-9)
    assert landing.fits(body, landed, robot)


def test_it_never_lands_on_furniture(box_room_data: dict) -> None:
    """The room's box stands at (0, 1.2): one dropped 1 m ahead of a robot at (0, 0.2) facing
    north would land on it."""
    layout = resolve(_layout(box_room_data))
    landing = ObstacleLanding(layout)
    body = place_object(BOX, 0, dynamic=True)
    robot = Pose(0.0, 0.2, 0.0)
    assert not landing.fits(body, Pose(0.0, 1.2, 180.0), robot)
    landed = landing.pose(body, 1.0, robot)
    assert abs(landed.y - 1.2) >= 0.45


@pytest.mark.slow
def test_the_world_and_the_lattice_put_it_in_the_same_place(box_room_data: dict) -> None:
    from brainnav.scene.settings import SimConfig
    from brainnav.sim.world import SimWorld
    from brainnav.types import MacroAction

    spec = _layout(box_room_data)
    start = spec.start.model_copy(update={"x": 1.0, "heading": 90.0})  # facing the door
    spec = spec.model_copy(update={"start": start})
    lattice = Lattice(resolve(spec), Pose(1.0, 0.0, 90.0))
    with SimWorld(spec, SimConfig(width=96, height=72)) as world:
        world.execute(MacroAction.STOP)
        world.execute(MacroAction.STOP)  # the second step fires the event
        box = next(o for o in world.objects() if o.id == "event-box")
        expected = lattice.landing(0, Pose(1.0, 0.0, 90.0))
        assert (box.x, box.y) == pytest.approx(expected[:2], abs=1e-5)
        assert box.x > 2.3
