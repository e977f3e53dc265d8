"""The embedded simulator: a MuJoCo scene the robot sees and moves in.

The robot moves kinematically: a macro action is a sequence of small sub-steps (2 cm, 3 deg),
each followed by a contact check, so a blocked move stops at the obstacle and says what it hit.
Ground truth (the world pose) and odometry (anchored at the start, optionally drifting) are kept
apart; only odometry is handed to the agent. Likewise an observation's views hold only what a
camera gives, and what the simulator knows besides (objects in view, free distance,
segmentation) travels apart in ``Observation.truth``.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Callable
from dataclasses import replace
from functools import lru_cache
from pathlib import Path
from typing import Any

import numpy as np

from brainnav.errors import SimulatorError
from brainnav.scene.landing import ObstacleLanding
from brainnav.scene.layout import Layout, PlacedObject, object_rooms, place_object, resolve
from brainnav.scene.loader import load_scene
from brainnav.scene.movers import Appearing, Walker
from brainnav.scene.schema import SceneObject, SceneSpec
from brainnav.scene.settings import ROBOT_LENGTH, ROBOT_WIDTH, SimConfig
from brainnav.sim import mjcf
from brainnav.sim._mujoco import mujoco
from brainnav.sim.render import OffscreenRenderer
from brainnav.sim.sightings import SceneModel, SightingModel
from brainnav.types import (
    Direction,
    MacroAction,
    MotionResult,
    Observation,
    Pose,
    SimTruth,
    View,
    ViewTruth,
    heading_difference,
    heading_vector,
)

CAMERA_GROUPS = (1, 1, 0, 0, 1, 1)  # objects, walls, ceiling, floor; not the robot nor hulls
# the depth and segmentation pass draws furniture's exact primitives instead of the merged
# meshes that stand in for them in colour, so depth is that of the exact shapes
SEGMENT_GROUPS = (1, 1, 1, 0, 1, 1)
_FREE_SPACE_GROUPS = np.array([0, 1, 0, 1, 0, 0], dtype=np.uint8)  # walls and hulls
#: Rays across each view's field of view for :meth:`SimWorld.sight`.
SIGHT_RAYS = 17
#: Metres beyond which a sight ray reports nothing (far past any trusted range).
SIGHT_CUTOFF = 50.0


def _yaw(heading: float) -> float:
    """MuJoCo yaw (radians, counter-clockwise from +x) of a compass heading."""
    return -math.radians(heading)


def _quat(heading: float) -> np.ndarray:
    half = _yaw(heading) / 2
    return np.array([math.cos(half), 0.0, 0.0, math.sin(half)])


class SimWorld:
    """One scene, one robot. Use as a context manager, or call :meth:`close`."""

    def __init__(self, scene: str | Path | SceneSpec = "lab", config: SimConfig | None = None,
                 seed: int | None = None) -> None:
        self.config = config or SimConfig()
        self.spec = scene if isinstance(scene, SceneSpec) else load_scene(scene)
        self.layout: Layout = resolve(self.spec)
        self.walkers = [
            Walker(person, place_object(
                SceneObject(id=person.id, category="person", colour=person.shirt,
                            name=person.name, x=person.waypoints[0][0],
                            y=person.waypoints[0][1]), 0, dynamic=True))
            for person in self.spec.persons
        ]
        landing = ObstacleLanding(self.layout)
        self.appearing = [
            Appearing(obstacle, place_object(
                SceneObject(id=obstacle.id, category=obstacle.category, colour=obstacle.colour,
                            size=obstacle.size, x=0.0, y=0.0), 0, dynamic=True), landing)
            for obstacle in self.spec.dynamic_obstacles
        ]
        dynamic: list[tuple[PlacedObject, str | None]] = [(w.body, w.spec.trousers)
                                                          for w in self.walkers]
        dynamic += [(a.body, None) for a in self.appearing]
        self.xml = mjcf.build_mjcf(self.layout, self.config, dynamic)
        try:
            self.model = _compile(self.xml)
        except ValueError as error:
            raise SimulatorError(f"scene {self.spec.name!r} does not compile: {error}") from error
        self.data = mujoco.MjData(self.model)
        self._index_model()
        self._renderer: OffscreenRenderer | None = None
        scene_model = SceneModel(self.model, self.data, self.geom_instance,
                                 self.instance_names, self._robot_body)
        # the layout keeps the scene's object order, so the two line up one to one
        labels = {placed.id: (obj.label, obj.attributes)
                  for placed, obj in zip(self.layout.objects, self.spec.objects, strict=True)
                  if obj.label is not None or obj.attributes}
        self._sightings = SightingModel(scene_model, self.layout.objects,
                                        lambda: [o for o in self.objects() if o.dynamic],
                                        self.config, labels, object_rooms(self.layout))
        self.start = Pose(self.spec.start.x, self.spec.start.y, self.spec.start.heading)
        self.reset(seed)

    # ----------------------------------------------------------------- model bookkeeping
    def _index_model(self) -> None:
        m = self.model
        self._qpos = [m.jnt_qposadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, name)]
                      for name in ("robot_x", "robot_y", "robot_yaw")]
        self._robot_body = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, mjcf.ROBOT_BODY)
        self._robot_hull = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, mjcf.ROBOT_HULL)
        self._cameras = {d: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_CAMERA, f"cam_{d.label}")
                         for d in Direction}
        self._mocap = {}
        for body in [w.body for w in self.walkers] + [a.body for a in self.appearing]:
            body_id = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, body.id)
            self._mocap[body.id] = int(m.body_mocapid[body_id])
        # every geom belongs to an instance: an object id, "wall", "floor" (or none: the robot)
        names = [obj.id for obj in self.layout.objects]
        names += [w.body.id for w in self.walkers] + [a.body.id for a in self.appearing]
        names += ["wall", "floor"]
        self.instance_names: tuple[str, ...] = tuple(names)
        index_of = {name: i for i, name in enumerate(names)}
        geom_instance = np.full(m.ngeom, -1, dtype=np.int32)
        for geom in range(m.ngeom):
            owner = int(m.geom_bodyid[geom])
            if owner == self._robot_body:
                continue
            if owner == 0:
                name = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, geom) or ""
                geom_instance[geom] = index_of["wall" if name.startswith("wall") else "floor"]
            else:
                body_name = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, owner)
                geom_instance[geom] = index_of.get(body_name, -1)
        self.geom_instance = geom_instance

    # ----------------------------------------------------------------------------- state
    def reset(self, seed: int | None = None) -> None:
        """Put the robot back at the start, the movers at their beginnings, time at zero."""
        self._rng = np.random.default_rng(seed)
        self.time = 0.0
        self.steps = 0
        self._true = self.start
        self._odometry = Pose(0.0, 0.0, 0.0)
        for walker in self.walkers:
            walker.travelled = 0.0
        for item in self.appearing:
            item.placed = None
            self.data.mocap_pos[self._mocap[item.body.id]] = (1e3, 1e3, mjcf.PARKED_Z)
        self._set_robot(self.start)
        self._sync_movers()
        self._check_triggers()
        mujoco.mj_forward(self.model, self.data)

    @property
    def true_pose(self) -> Pose:
        """Ground-truth pose in the scene frame (for evaluation, never for the agent)."""
        return self._true

    @property
    def odometry(self) -> Pose:
        """The pose the robot believes, in a frame anchored at its start pose."""
        return self._odometry

    def world_to_odometry(self, pose: Pose) -> Pose:
        return pose.relative_to(self.start)

    def objects(self) -> list[PlacedObject]:
        """Every object present now: static ones, walking persons, obstacles that appeared."""
        present = list(self.layout.objects)
        for walker in self.walkers:
            pose = walker.pose
            present.append(_moved(walker.body, pose))
        for item in self.appearing:
            if item.placed is not None:
                present.append(_moved(item.body, item.placed))
        return present

    def _set_robot(self, pose: Pose) -> None:
        qpos = self.data.qpos
        qpos[self._qpos[0]], qpos[self._qpos[1]] = pose.x, pose.y
        qpos[self._qpos[2]] = _yaw(pose.heading)

    def _sync_movers(self) -> None:
        for walker in self.walkers:
            pose = walker.pose
            slot = self._mocap[walker.body.id]
            self.data.mocap_pos[slot] = (pose.x, pose.y, 0.0)
            self.data.mocap_quat[slot] = _quat(pose.heading)

    def _check_triggers(self) -> None:
        for item in self.appearing:
            if item.due(self.steps, self._true):
                item.placed = item.place_for(self._true)
                slot = self._mocap[item.body.id]
                self.data.mocap_pos[slot] = (item.placed.x, item.placed.y, 0.0)
                self.data.mocap_quat[slot] = _quat(item.placed.heading)

    def _contact(self) -> str | None:
        """Id of what the robot's body touches now, if anything."""
        mujoco.mj_kinematics(self.model, self.data)
        mujoco.mj_collision(self.model, self.data)
        hull = self._robot_hull
        for index in range(self.data.ncon):
            contact = self.data.contact[index]
            if hull in (contact.geom1, contact.geom2) and contact.dist < 0:
                other = contact.geom2 if contact.geom1 == hull else contact.geom1
                instance = self.geom_instance[other]
                return self.instance_names[instance] if instance >= 0 else "unknown"
        return None

    def _advance_time(self, dt: float) -> None:
        self.time += dt
        robot = (self._true.x, self._true.y)
        for walker in self.walkers:
            walker.advance(dt, self.time, robot)
        self._sync_movers()

    # ---------------------------------------------------------------------------- motion
    def execute(self, action: MacroAction, distance: float | None = None) -> MotionResult:
        """Carry out one macro action over simulated time, stopping at the first contact.

        ``distance`` overrides the step length of a forward or backward move (the motion unit
        uses it to back out of a blocked move).
        """
        start_time = self.time
        length = self.config.step_length if distance is None else distance
        before = self._true
        hit: str | None = None
        if action.turn:
            hit = self._turn(action.turn)
        if hit is None and action.translation:
            hit = self._translate(action.translation * length)
        if action is MacroAction.STOP:
            self._advance_time(self.config.stop_duration)
        after = self._true
        moved = before.distance_to(after)
        turned = heading_difference(after.heading, before.heading)
        if action is MacroAction.TURN_AROUND and abs(turned) > 179.0:
            turned = 180.0
        self._update_odometry(moved * (1 if action.translation >= 0 else -1), turned)
        self.steps += 1
        self._check_triggers()
        mujoco.mj_kinematics(self.model, self.data)
        return MotionResult(action=action, pose=self._odometry, collided=hit is not None,
                            obstacle=hit, distance_moved=moved, angle_turned=turned,
                            duration=self.time - start_time)

    def _translate(self, distance: float) -> str | None:
        steps = max(1, math.ceil(abs(distance) / self.config.translation_substep))
        increment = distance / steps
        return self._sweep(steps, abs(increment) / self.config.linear_speed,
                           lambda origin, index: origin.moved(increment * index))

    def _turn(self, degrees: float) -> str | None:
        """Turn in place; a turn the body cannot finish turns back to where it started (the
        way it came is free), as a blocked move backs out, so the robot keeps facing along
        the ways of its map rather than stuck askew against what it touched."""
        start = self._true
        steps = max(1, math.ceil(abs(degrees) / self.config.rotation_substep))
        increment = degrees / steps
        hit = self._sweep(steps, abs(increment) / self.config.angular_speed,
                          lambda origin, index: Pose(origin.x, origin.y,
                                                     origin.heading + increment * index))
        if hit is not None and self._true != start:
            undone = abs(heading_difference(self._true.heading, start.heading))
            self._advance_time(undone / self.config.angular_speed)
            self._set_robot(start)
            self._true = start
        return hit

    def _sweep(self, steps: int, dt: float, pose_at: Callable[[Pose, int], Pose]) -> str | None:
        """Move through ``steps`` sub-poses, checking contacts at each; stop before a contact.

        Each sub-pose is computed from the origin, so sub-steps do not pile up rounding errors.
        """
        origin = self._true
        for index in range(1, steps + 1):
            candidate = pose_at(origin, index)
            self._set_robot(candidate)
            self._advance_time(dt)
            hit = self._contact()
            if hit is not None:
                self._set_robot(self._true)
                return hit
            self._true = candidate
        return None

    def drive(self, linear: float, angular: float, dt: float) -> str | None:
        """Drive at a velocity for ``dt`` seconds, stopping at the first contact.

        ``linear`` is m/s forward, ``angular`` rad/s counter-clockwise (a ROS Twist), so a
        velocity stream such as ``/cmd_vel`` can be integrated. Returns what was hit, if
        anything. Odometry follows the motion exactly (no odometry noise here).
        """
        if linear == 0.0 and angular == 0.0:
            self._advance_time(dt)
            return None
        rate = -math.degrees(angular)  # clockwise degrees per second
        cfg = self.config
        steps = max(1, math.ceil(max(abs(linear) * dt / cfg.translation_substep,
                                     abs(rate) * dt / cfg.rotation_substep)))
        sub = dt / steps
        before = self._true
        poses = [before]
        for _ in range(steps):  # midpoint rule: half the turn, the move, the other half
            poses.append(poses[-1].moved(linear * sub, rate * sub / 2).moved(0.0, rate * sub / 2))
        hit = self._sweep(steps, sub, lambda origin, index: poses[index])
        self._odometry = self._true.relative_to(before).in_world(self._odometry)
        self._check_triggers()
        return hit

    def _update_odometry(self, distance: float, turned: float) -> None:
        cfg = self.config
        if cfg.odometry_rotation_noise and turned:
            turned += float(self._rng.normal(0.0, cfg.odometry_rotation_noise))
        if cfg.odometry_translation_noise and distance:
            distance *= 1.0 + float(self._rng.normal(0.0, cfg.odometry_translation_noise))
        self._odometry = self._odometry.moved(0.0, turned).moved(distance)

    def teleport(self, pose: Pose) -> None:
        """Place the robot at a world pose (tests, evaluation set-up); odometry follows."""
        self._true = pose
        self._odometry = self.world_to_odometry(pose)
        self._set_robot(pose)
        mujoco.mj_kinematics(self.model, self.data)

    # --------------------------------------------------------------------------- sensing
    @property
    def renderer(self) -> OffscreenRenderer:
        if self._renderer is None:
            # the only meshes are merged furniture, drawn in colour only
            meshes = np.flatnonzero(self.model.geom_type == mujoco.mjtGeom.mjGEOM_MESH.value)
            self._renderer = OffscreenRenderer(self.model, self.config.width, self.config.height,
                                               CAMERA_GROUPS, SEGMENT_GROUPS, meshes)
        return self._renderer

    def capture(self) -> Observation:
        """The four views (front, right, back, left), the odometry pose, and apart from them
        the simulator's truth about each view."""
        if self.config.capture_mode == "turn":
            taken = self._capture_turning()
        else:
            mujoco.mj_kinematics(self.model, self.data)
            mujoco.mj_camlight(self.model, self.data)
            taken = [self._view(direction, direction) for direction in Direction]
        truth = SimTruth(views=tuple(t for _, t in taken), instance_names=self.instance_names)
        return Observation(views=tuple(v for v, _ in taken), pose=self._odometry,
                           time=self.time, truth=truth)

    def capture_view(self, direction: Direction = Direction.FRONT, *,
                     depth: bool | None = None) -> tuple[View, ViewTruth]:
        """One camera's picture now and the truth about it (a streaming camera's frame);
        ``depth`` overrides the config's for this frame (a server renders it when wanted)."""
        mujoco.mj_kinematics(self.model, self.data)
        mujoco.mj_camlight(self.model, self.data)
        return self._view(direction, direction, depth)

    def _capture_turning(self) -> list[tuple[View, ViewTruth]]:
        """Take the views as the paper's robot does: turn clockwise 90 deg between photos."""
        taken: list[tuple[View, ViewTruth]] = []
        original = self._true
        for direction in Direction:
            target = Pose(original.x, original.y, original.heading + direction.offset)
            if direction is not Direction.FRONT:
                # turning takes time (walkers move on) but a blocked turn must not lose a view
                self._turn(heading_difference(target.heading, self._true.heading))
                self._true = target
                self._set_robot(target)
            mujoco.mj_kinematics(self.model, self.data)
            mujoco.mj_camlight(self.model, self.data)
            taken.append(self._view(Direction.FRONT, direction))
        self._turn(heading_difference(original.heading, self._true.heading))
        self._true = original
        self._set_robot(original)
        mujoco.mj_kinematics(self.model, self.data)
        return taken

    def _view(self, camera: Direction, direction: Direction,
              wants_depth: bool | None = None) -> tuple[View, ViewTruth]:
        renderer = self.renderer
        camera_id = self._cameras[camera]
        rgb = renderer.rgb(self.data, camera_id)
        depth = segmentation = None
        wants_depth = self.config.depth if wants_depth is None else wants_depth
        if wants_depth or self.config.segmentation:
            metres, geoms = renderer.depth_and_geoms(self.data, camera_id)
            depth = metres if wants_depth else None
            if self.config.segmentation:
                segmentation = np.where(geoms >= 0, self.geom_instance[geoms], -1).astype(np.int32)
        heading = self._true.heading + camera.offset
        view = View(direction=direction, heading=self._odometry.heading + direction.offset,
                    rgb=rgb, depth=depth)
        truth = ViewTruth(objects=self._sightings.sightings(self._true, heading),
                          free_distance=self.free_distance(heading),
                          sight=self.sight(heading), segmentation=segmentation)
        return view, truth

    def sight(self, heading: float) -> tuple[tuple[float, float], ...]:
        """How far the camera sees at its height across its field of view: (bearing from
        the view's centre, metres to the first wall or hull; inf for none), SIGHT_RAYS of
        them, as the columns of a depth image would tell."""
        half = self.config.hfov / 2
        bearings = np.linspace(-half, half, SIGHT_RAYS)
        vectors = np.array([(*heading_vector(heading + float(b)), 0.0) for b in bearings])
        origin = np.array([self._true.x, self._true.y, self.config.camera_height])
        geomid = np.zeros(SIGHT_RAYS, dtype=np.int32)
        hits = np.zeros(SIGHT_RAYS, dtype=np.float64)
        # one call for all the rays, as the sightings cast theirs
        mujoco.mj_multiRay(self.model, self.data, origin, vectors.ravel(), _FREE_SPACE_GROUPS, 1,
                           self._robot_body, geomid, hits, None, SIGHT_RAYS, SIGHT_CUTOFF)
        return tuple((round(float(b), 2), round(float(d), 3) if d >= 0 else math.inf)
                     for b, d in zip(bearings, hits, strict=True))

    def free_distance(self, heading: float) -> float:
        """How far the body could drive along a world heading before touching anything."""
        fx, fy = heading_vector(heading)
        vec = np.array([fx, fy, 0.0])
        best = math.inf
        geomid = np.zeros(1, dtype=np.int32)
        for lateral in (-ROBOT_WIDTH / 2, 0.0, ROBOT_WIDTH / 2):
            origin = np.array([self._true.x + lateral * fy, self._true.y - lateral * fx, 0.1])
            dist = mujoco.mj_ray(self.model, self.data, origin, vec, _FREE_SPACE_GROUPS, 1,
                                 self._robot_body, geomid)
            if dist >= 0:
                best = min(best, dist)
        return max(0.0, best - ROBOT_LENGTH / 2)

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    def __enter__(self) -> SimWorld:
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()


def _compile(xml: str) -> Any:
    """The compiled model of a scene's MJCF, a copy of its own: parsing the merged meshes
    costs more than the rest of a world's set-up, and evaluation builds the same scenes
    again and again in one process."""
    return copy.copy(_compiled(xml))


@lru_cache(maxsize=8)
def _compiled(xml: str) -> Any:
    return mujoco.MjModel.from_xml_string(xml)


def _moved(body: PlacedObject, pose: Pose) -> PlacedObject:
    return replace(body, x=pose.x, y=pose.y, heading=pose.heading)
