"""Free space from depth: synthetic images, the simulator's truth, the perceiver, the veto."""

from __future__ import annotations

import math
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

from brainnav.agent.loop import DepthVeto
from brainnav.cli.main import main
from brainnav.episode import read_episode
from brainnav.interfaces import Capability
from brainnav.mapping import DualMap, MapState
from brainnav.perception.depth import (
    LIMO_CAMERA_HEIGHT,
    LIMO_HEIGHT,
    LIMO_HFOV,
    LIMO_LENGTH,
    LIMO_WIDTH,
    DepthFreeSpace,
    DepthPerceiver,
)
from brainnav.robots.sim import SimRobot
from brainnav.scene import settings as sim_config
from brainnav.scene.occupancy import occupancy_grid
from brainnav.scene.settings import ROBOT_TURN_RADIUS, SimConfig
from brainnav.sim.world import SimWorld
from brainnav.types import (
    Action,
    ActionKind,
    Decision,
    Direction,
    MacroAction,
    Observation,
    Perception,
    Pose,
    View,
    ViewPerception,
    ViewTruth,
)
from quick_runs import no_reports

FRONT = LIMO_LENGTH / 2  # the body's front is this far ahead of the simulator's camera


def synthetic(width: int = 160, height: int = 120, *,
              boxes: tuple[tuple[float, float, float, float, float], ...] = (),
              floor: bool = True) -> np.ndarray:
    """Depth (along the optical axis) a level DaBai at 0.23 m sees: a floor and upright faces
    (distance ahead, left edge, right edge, bottom, top; metres, +right, +up from the floor)."""
    focal = (width / 2) / math.tan(math.radians(LIMO_HFOV) / 2)
    right = ((np.arange(width) + 0.5 - width / 2) / focal)[None, :]
    up = ((height / 2 - np.arange(height) - 0.5) / focal)[:, None]
    depth = np.full((height, width), np.inf)
    if floor:
        with np.errstate(divide="ignore"):
            ground = np.where(up < 0, LIMO_CAMERA_HEIGHT / -up, np.inf)
        depth = np.minimum(depth, np.broadcast_to(ground, depth.shape))
    for ahead, left, right_edge, bottom, top in boxes:
        x, h = right * ahead, LIMO_CAMERA_HEIGHT + up * ahead
        face = (x >= left) & (x <= right_edge) & (h >= bottom) & (h <= top)
        depth = np.where(face, np.minimum(depth, ahead), depth)
    return depth.astype(np.float32)


def test_the_camera_and_body_match_the_simulated_limo() -> None:
    assert (LIMO_HFOV, LIMO_CAMERA_HEIGHT) == (sim_config.DABAI_HFOV, sim_config.CAMERA_HEIGHT)
    assert (LIMO_WIDTH, LIMO_LENGTH, LIMO_HEIGHT) == (
        sim_config.ROBOT_WIDTH, sim_config.ROBOT_LENGTH, sim_config.ROBOT_HEIGHT)


# ---------------------------------------------------------------- synthetic images
def test_a_wall_ahead_is_the_free_distance_and_the_floor_is_not_an_obstacle() -> None:
    estimator = DepthFreeSpace()
    open_floor = estimator.measure(synthetic())
    assert open_floor.obstacle is None and open_floor.free_distance is not None
    assert open_floor.free_distance > 3.0  # the floor is seen far ahead: free, not blocked
    wall = estimator.measure(synthetic(boxes=((2.0, -3.0, 3.0, 0.0, 2.5),)))
    assert wall.obstacle == pytest.approx(2.0 - FRONT, abs=0.01)
    assert wall.free_distance == wall.obstacle and wall.walkable(0.5)


def test_only_what_the_body_would_touch_counts() -> None:
    estimator = DepthFreeSpace()
    beside = ((0.6, 0.3, 1.0, 0.0, 0.5),)  # a box 0.3 m right of the centre line
    overhead = ((0.6, -1.0, 1.0, 0.4, 0.45),)  # a table top over the body's height
    kerb = ((0.6, -1.0, 1.0, 0.0, 0.03),)  # lower than the floor clearance
    for boxes in (beside, overhead, kerb):
        assert estimator.measure(synthetic(boxes=boxes)).obstacle is None, boxes
    edge = ((0.6, 0.1, 1.0, 0.0, 0.5),)  # its edge reaches into the body's width
    assert estimator.measure(synthetic(boxes=edge)).obstacle == pytest.approx(0.6 - FRONT,
                                                                               abs=0.01)


@pytest.mark.parametrize("invalid", [0.0, math.nan, math.inf])
def test_invalid_depth_is_unknown_never_free_nor_an_obstacle_at_zero(invalid: float) -> None:
    estimator = DepthFreeSpace()
    blank = estimator.measure(np.full((120, 160), invalid, dtype=np.float32))
    assert blank.free_distance is None and blank.obstacle is None and blank.known == 0.0
    assert not blank.walkable(0.5)
    # a hole of invalid pixels right ahead: nothing at 0 m, and not free beyond what is seen
    depth = synthetic()
    depth[40:, 60:100] = invalid
    holed = estimator.measure(depth)
    assert holed.obstacle is None
    assert holed.free_distance is not None and holed.free_distance < 1.0
    # the same hole in front of a wall still lets the wall through
    walled = synthetic(boxes=((1.5, -3.0, 3.0, 0.0, 2.5),))
    walled[70:, 70:90] = invalid
    assert estimator.measure(walled).obstacle == pytest.approx(1.5 - FRONT, abs=0.01)


def test_a_few_stray_pixels_are_not_an_obstacle() -> None:
    depth = synthetic(boxes=((3.0, -3.0, 3.0, 0.0, 2.5),))
    depth[55, 80] = depth[56, 81] = 0.4  # speckle
    assert DepthFreeSpace().measure(depth).obstacle == pytest.approx(3.0 - FRONT, abs=0.01)


# --------------------------------------------------------- against the simulator
def _inside_poses(world: SimWorld, rng: np.random.Generator, count: int) -> list[Pose]:
    """Poses where the robot can stand inside the building (every view ends on something)."""
    grid = occupancy_grid(world.layout, inflation=ROBOT_TURN_RADIUS)
    free = np.argwhere(grid.free)
    poses: list[Pose] = []
    while len(poses) < count:
        row, col = free[rng.integers(len(free))]
        x, y = grid.cell_to_world(int(row), int(col))
        pose = Pose(x, y, float(rng.uniform(0, 360)))
        world.teleport(pose)
        if all(math.isfinite(world.free_distance(pose.heading + d.offset)) for d in Direction):
            poses.append(pose)
    return poses


#: |depth - truth| of the free distance, measured on 5 scenes x 40 poses x 4 views at 320x240
#: (781 views): median 0.017 m, 90th percentile 0.12 m; where the truth is a wall (491 views):
#: median 0.012 m, and depth never farther than the truth by more than 0.002 m. Larger
#: differences are the simulator's collision hulls: a chair's, table's or plant's hull is its
#: whole bounding box, and depth sees the floor between the legs (or under the leaves).
TOLERANCE = 0.03  # median, metres
SHARE_WITHIN = (0.15, 0.8)  # at least 80 % of views within 0.15 m (at 160x120 here)


def _depth_and_truth(scenes: tuple[str, ...], seed: int, poses: int
                     ) -> Iterator[tuple[np.ndarray, ViewTruth]]:
    """Each view's depth image and the simulator's truth, from poses inside the scenes."""
    rng = np.random.default_rng(seed)
    for scene in scenes:
        with SimWorld(scene, SimConfig(width=160, height=120, depth=True), seed=0) as world:
            for pose in _inside_poses(world, rng, poses):
                world.teleport(pose)
                observation = world.capture()
                assert observation.truth is not None
                for view, truth in zip(observation.views, observation.truth.views,
                                       strict=True):
                    assert view.depth is not None
                    yield view.depth, truth


@pytest.mark.slow  # a MuJoCo world
def test_free_distance_from_depth_matches_the_simulators_truth() -> None:
    errors = []
    for depth, truth in _depth_and_truth(("lab", "corridor", "meeting-room", "open-area",
                                          "random:3"), 7, 6):
        measured = DepthFreeSpace().measure(depth)
        if measured.free_distance is not None and truth.free_distance < 9.5:
            errors.append(measured.free_distance - truth.free_distance)
    gaps = np.abs(np.array(errors))
    assert len(gaps) >= 80
    assert float(np.median(gaps)) <= TOLERANCE, np.sort(gaps)
    within, share = SHARE_WITHIN
    assert float(np.mean(gaps <= within)) >= share, np.sort(gaps)


@pytest.mark.slow  # a MuJoCo world
def test_the_sight_from_depth_agrees_with_the_simulators_rays() -> None:
    gaps: list[float] = []
    for depth, truth in _depth_and_truth(("lab", "random:3"), 11, 4):
        sight = DepthFreeSpace().sight(depth)
        assert len(sight) == 17 and all(-35.5 <= b <= 35.5 for b, _ in sight)
        bearings = np.array([b for b, _ in truth.sight])
        ranges = np.array([d for _, d in truth.sight])
        for bearing, distance in sight:
            ray = float(ranges[np.argmin(np.abs(bearings - bearing))])
            if math.isfinite(distance) and math.isfinite(ray) and ray < 6.0:
                gaps.append(abs(distance - ray))
    # the depth band (floor clearance to the body's top) sees what the camera-height ray
    # does: within centimetres mostly; the rest where the rays meet an object's convex hull
    # and the depth its mesh (between a chair's legs), or a band's edge another surface
    gaps_m = np.array(gaps)
    assert len(gaps_m) >= 200
    assert float(np.median(gaps_m)) <= 0.1, np.sort(gaps_m)
    assert float(np.mean(gaps_m <= 0.3)) >= 0.75, np.sort(gaps_m)


@pytest.mark.slow  # a MuJoCo world
def test_walls_and_solid_things_are_measured_within_a_few_centimetres(box_room_data: dict
                                                                       ) -> None:
    from brainnav.scene.schema import SceneSpec

    # only walls, a box and a cabinet: shapes whose hull is what the camera sees
    box_room_data["objects"] = [
        {"id": "box", "category": "box", "x": 0.0, "y": 1.2},
        {"id": "cabinet", "category": "cabinet", "x": 1.2, "y": -1.5},
    ]
    spec = SceneSpec.model_validate(box_room_data)
    rng = np.random.default_rng(3)
    errors = []
    with SimWorld(spec, SimConfig(width=160, height=120, depth=True), seed=0) as world:
        for pose in _inside_poses(world, rng, 10):
            world.teleport(pose)
            observation = world.capture()
            assert observation.truth is not None
            for view, truth in zip(observation.views, observation.truth.views, strict=True):
                assert view.depth is not None
                free = DepthFreeSpace().measure(view.depth).free_distance
                assert free is not None
                errors.append(free - truth.free_distance)
    error = np.array(errors)
    # never (much) farther than the truth: the veto errs on the side of caution
    assert float(error.max()) <= 0.05, np.sort(error)
    assert float(np.median(np.abs(error))) <= 0.03, np.sort(error)


# ------------------------------------------------------------------- the perceiver
def test_the_depth_perceiver_reports_free_ways_and_no_objects() -> None:
    wall = synthetic(boxes=((0.5, -3.0, 3.0, 0.0, 2.5),))
    views = tuple(View(d, d.offset, np.zeros((120, 160, 3), np.uint8),
                       wall if d is Direction.FRONT else synthetic()) for d in Direction)
    perception = DepthPerceiver(0.5).perceive(Observation(views, Pose(0, 0, 0)))
    front, right = perception.view(Direction.FRONT), perception.view(Direction.RIGHT)
    assert not front.walkable and front.free_distance == pytest.approx(0.5 - FRONT, abs=0.01)
    assert right.walkable and right.free_distance > 3.0
    assert all(not v.objects for v in perception.views)
    assert "blocked at 0.3 m" in front.description
    assert DepthPerceiver.requires == frozenset({Capability.DEPTH})


@pytest.mark.slow  # a MuJoCo world
def test_a_depth_perceiver_episode_in_the_simulator(tmp_path: Path) -> None:
    code = main(["run", "Go forward two steps then stop", "--perception", "depth",
                 "--width", "96", "--height", "72", "--no-experience", "--out",
                 str(tmp_path / "run"), "--max-steps", "4", *no_reports(tmp_path)])
    assert code == 0
    episode = read_episode(tmp_path / "run")
    assert episode.header.perception == "depth"
    assert episode.header.configs["robot"]["depth"] is True  # rendered because it is needed
    for step in episode.steps:
        assert all(not v.objects for v in step.perception)
        assert all(math.isfinite(v.free_distance) for v in step.perception)
    assert any(v.walkable for s in episode.steps for v in s.perception)


def test_the_depth_perceiver_is_refused_on_a_robot_without_depth(
        capsys: pytest.CaptureFixture[str]) -> None:
    code = main(["run", "Find a blue trash can", "--robot", "ros2", "--perception", "depth"])
    assert code == 2
    assert "needs depth" in capsys.readouterr().err


# ------------------------------------------------------------------- the veto's logic
def _decision(kind: ActionKind, commands: tuple[MacroAction, ...], place: int | None = None,
              path: tuple[int, ...] = ()) -> Decision:
    return Decision("t", (), Action(kind, place, path), commands)


def _views(blocked: Direction | None, ahead: float = 0.45) -> Observation:
    wall = synthetic(boxes=((ahead, -3.0, 3.0, 0.0, 2.5),))
    return Observation(tuple(View(d, d.offset, np.zeros((120, 160, 3), np.uint8),
                                  wall if d is blocked else synthetic()) for d in Direction),
                       Pose(0, 0, 0))


def _map_state() -> MapState:
    views = tuple(ViewPerception(d, d.offset, (), True, 3.0) for d in Direction)
    return DualMap(0.5).update(Pose(0, 0, 0), Perception(views))


@pytest.mark.parametrize(("commands", "blocked", "refused"), [
    ((MacroAction.FORWARD,), Direction.FRONT, True),
    ((MacroAction.FORWARD,), Direction.LEFT, False),
    ((MacroAction.TURN_LEFT, MacroAction.FORWARD), Direction.LEFT, True),
    ((MacroAction.BACKWARD,), Direction.BACK, True),
    ((MacroAction.TURN_RIGHT, MacroAction.TURN_RIGHT, MacroAction.FORWARD), Direction.BACK,
     True),
    ((MacroAction.TURN_AROUND,), Direction.BACK, False),  # a turn drives nowhere
    ((MacroAction.STOP,), Direction.FRONT, False),
])
def test_the_veto_checks_the_view_the_move_drives_along(
        commands: tuple[MacroAction, ...], blocked: Direction, refused: bool) -> None:
    state = _map_state()
    veto = DepthVeto().check(_decision(ActionKind.MACRO, commands), _views(blocked),
                              state, 0.5)
    assert (veto is not None) is refused
    if veto is not None:
        assert veto.view is blocked and veto.step_length == 0.5
        assert veto.free_distance == pytest.approx(0.45 - FRONT, abs=0.01)


def test_a_longer_run_is_checked_over_its_whole_length() -> None:
    state = _map_state()
    depth_veto = DepthVeto()
    observation = _views(Direction.FRONT, ahead=1.0)  # 0.84 m from the body's front
    one = _decision(ActionKind.MACRO, (MacroAction.FORWARD,))
    two = _decision(ActionKind.MACRO, (MacroAction.FORWARD, MacroAction.FORWARD))
    assert depth_veto.check(one, observation, state, 0.5) is None
    veto = depth_veto.check(two, observation, state, 0.5)
    assert veto is not None and veto.step_length == 1.0


def test_a_backtrack_is_checked_along_its_first_leg() -> None:
    state = _map_state()
    right = next(c for c in state.candidates
                 if c.direction is Direction.RIGHT)
    path = (state.current, right.place)
    decision = _decision(ActionKind.BACKTRACK, (), right.place, path)
    assert DepthVeto().check(decision, _views(Direction.RIGHT), state,
                              0.5) is not None
    assert DepthVeto().check(decision, _views(Direction.FRONT), state,
                              0.5) is None


def test_unknown_depth_never_refuses() -> None:
    state = _map_state()
    blank = Observation(tuple(View(d, d.offset, np.zeros((120, 160, 3), np.uint8),
                                   np.zeros((120, 160), np.float32)) for d in Direction),
                        Pose(0, 0, 0))
    forward = _decision(ActionKind.MACRO, (MacroAction.FORWARD,))
    assert DepthVeto().check(forward, blank, state, 0.5) is None


@pytest.mark.slow  # a MuJoCo world
def test_the_sim_renders_depth_for_the_veto_where_perception_can_be_wrong() -> None:
    from brainnav.compose import Sections, resolve

    def robot_depth(perception: str | None = None, level: float = 0.0, **run: object) -> bool:
        sections = Sections()
        for key, value in run.items():
            sections.set("run", key, value)
        if perception:
            sections.set("perception", "type", perception)
        if level:
            sections.set("noise", "level", level)
        return bool(resolve(sections).robot.config.depth)

    # the simulator's own free distances: depth could only agree, so no depth is rendered
    assert not robot_depth() and not robot_depth("blind")
    # a perceiver that can be wrong gets the veto, and so depth, unless it is turned off
    assert robot_depth(level=0.5) and robot_depth("depth")
    assert not robot_depth(level=0.5, depth_veto=False)
    sections = Sections()
    sections.set("robot", "depth", False)
    assert not resolve(sections).robot.config.depth  # said so: no depth, no veto
    assert SimRobot("lab", SimConfig(width=32, height=24)).provides >= {Capability.RGB}


def pitched(pitch: float, width: int = 160, height: int = 120,
            wall: float | None = None) -> np.ndarray:
    """Depth a camera pitched ``pitch`` degrees down sees of a floor and a wall ``wall`` m
    ahead (along its optical axis, as a driver publishes it)."""
    focal = (width / 2) / math.tan(math.radians(LIMO_HFOV) / 2)
    up = ((height / 2 - np.arange(height) - 0.5) / focal)[:, None] * np.ones((1, width))
    tilt = math.radians(pitch)
    ahead = math.cos(tilt) + up * math.sin(tilt)  # per metre along the optical axis
    rise = up * math.cos(tilt) - math.sin(tilt)
    with np.errstate(divide="ignore", invalid="ignore"):
        depth = np.where(rise < 0, LIMO_CAMERA_HEIGHT / -rise, np.inf)
        if wall is not None:
            depth = np.minimum(depth, np.where(ahead > 0, wall / ahead, np.inf))
    return depth.astype(np.float32)


def test_a_pitched_camera_needs_its_pitch_and_then_measures_as_a_level_one() -> None:
    from brainnav.perception.depth import DepthCamera

    tilted = DepthFreeSpace(DepthCamera(pitch=15.0))
    assert tilted.measure(pitched(15.0)).obstacle is None  # the floor stays floor
    wall = tilted.measure(pitched(15.0, wall=1.2)).obstacle
    assert wall == pytest.approx(1.2 - FRONT, abs=0.02)
    # read as if level, the floor ahead rises into the body's height: a phantom obstacle
    assert DepthFreeSpace().measure(pitched(15.0)).obstacle is not None

