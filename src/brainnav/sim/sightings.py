"""Ground-truth object lists per view: what a perfect vision model would report.

Visibility is measured with rays, not extra render passes: each object carries a 3x3x3 grid
of sample points inside its bounding box; a point counts as seen when it lies in the camera's
frustum and the first surface on the ray towards it is the object itself (or nothing before
the point). The visible fraction is the share of the object's points seen. Everything is
vectorised over all objects at once, since this runs for every view of every step.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from brainnav.geometry import rectangle_distance
from brainnav.scene.layout import PlacedObject
from brainnav.scene.settings import SimConfig
from brainnav.sim._mujoco import mujoco
from brainnav.types import (
    Footprint,
    ObjectSighting,
    Pose,
    heading_difference,
    heading_of,
    heading_vector,
)

# object visuals, walls, and the exact primitives of furniture drawn as merged meshes (the
# meshes lie inside them, so the primitives answer every ray that meets an object)
_SIGHT_GROUPS = np.array([1, 1, 1, 0, 0, 0], dtype=np.uint8)
_GRID = np.array([-0.35, 0.0, 0.35])
_HEIGHTS = np.array([0.15, 0.5, 0.85])
_POINTS_PER_OBJECT = len(_GRID) ** 2 * len(_HEIGHTS)
_OCCLUSION_TOLERANCE = 0.03  # metres


def footprint_distance(obj: PlacedObject, x: float, y: float) -> float:
    """Distance from a point to the nearest point of an object's footprint (0 inside)."""
    return float(rectangle_distance(np.array([[x, y]]), obj.footprint())[0])


def sample_points(obj: PlacedObject) -> np.ndarray:
    """The object's 27 sample points in the world, (27, 3)."""
    cx, cy = obj.footprint_centre()
    fx, fy = heading_vector(obj.heading)
    w, d, h = obj.size
    grids = np.meshgrid(_GRID * w, _GRID * d, obj.z + _HEIGHTS * h, indexing="ij")
    gx, gy, gz = (g.ravel() for g in grids)
    # local x is the object's right (fy, -fx), local y its front (fx, fy)
    return np.stack([cx + gx * fy + gy * fx, cy - gx * fx + gy * fy, gz], axis=1)


@dataclass(frozen=True, eq=False)
class _ObjectTable:
    """Objects as arrays: footprint frames for distances, sample points for visibility."""

    objects: tuple[PlacedObject, ...]
    centres: np.ndarray  # (N, 2) footprint centres
    fronts: np.ndarray  # (N, 2) unit vectors along each footprint's depth
    halves: np.ndarray  # (N, 2) half width, half depth
    points: np.ndarray  # (N * 27, 3)
    instances: np.ndarray  # (N,) segmentation instance of each object

    @classmethod
    def build(cls, objects: list[PlacedObject], index: dict[str, int]) -> _ObjectTable:
        centres = np.array([o.footprint_centre() for o in objects]).reshape(-1, 2)
        fronts = np.array([heading_vector(o.heading) for o in objects]).reshape(-1, 2)
        halves = np.array([(o.size[0] / 2, o.size[1] / 2) for o in objects]).reshape(-1, 2)
        points = (np.concatenate([sample_points(o) for o in objects]) if objects
                  else np.zeros((0, 3)))
        instances = np.array([index[o.id] for o in objects], dtype=np.int64)
        return cls(tuple(objects), centres, fronts, halves, points, instances)

    def plus(self, other: _ObjectTable) -> _ObjectTable:
        """Both tables as one (static objects plus the movers of this moment)."""
        return _ObjectTable(self.objects + other.objects,
                            *(np.concatenate([getattr(self, name), getattr(other, name)])
                              for name in ("centres", "fronts", "halves", "points",
                                           "instances")))

    def distances(self, x: float, y: float) -> np.ndarray:
        rel = np.array([x, y]) - self.centres
        along_front = np.einsum("ij,ij->i", rel, self.fronts)
        along_right = rel[:, 0] * self.fronts[:, 1] - rel[:, 1] * self.fronts[:, 0]
        out_x = np.maximum(np.abs(along_right) - self.halves[:, 0], 0.0)
        out_y = np.maximum(np.abs(along_front) - self.halves[:, 1], 0.0)
        return np.hypot(out_x, out_y)


@dataclass(frozen=True, eq=False)
class SceneModel:
    """The parts of a compiled scene the rays need (handed over by the world that built it)."""

    model: Any  # mujoco.MjModel
    data: Any  # mujoco.MjData, moved by the world
    geom_instance: np.ndarray  # (ngeom,) instance index of each geom, -1 = the robot
    instance_names: tuple[str, ...]
    robot_body: int  # the body the rays start inside and must ignore


class SightingModel:
    """Per-view object lists of one scene: static objects once, movers at each call."""

    def __init__(self, scene: SceneModel, static: Sequence[PlacedObject],
                 movers: Callable[[], list[PlacedObject]], config: SimConfig,
                 labels: Mapping[str, tuple[str | None, tuple[str, ...]]] | None = None,
                 rooms: Mapping[str, str] | None = None) -> None:
        self._scene = scene
        self._rooms = dict(rooms or {})  # object id -> the type of the room it stands in
        # object id -> the scene file's free-text label and attributes, where it gave any
        self._labels = dict(labels or {})
        self._movers = movers
        self._config = config
        self._index = {name: i for i, name in enumerate(scene.instance_names)}
        self._static = _ObjectTable.build(list(static), self._index)
        self._tan_h = math.tan(math.radians(config.hfov / 2))
        self._tan_v = math.tan(math.radians(config.vfov / 2))

    def _table(self) -> _ObjectTable:
        moving = self._movers()
        if not moving:
            return self._static
        # only the movers are rebuilt: the static table is made once per world
        return self._static.plus(_ObjectTable.build(moving, self._index))

    def sightings(self, robot: Pose, heading: float) -> tuple[ObjectSighting, ...]:
        """Objects seen by a camera at the robot's position looking along a world heading."""
        scene, config = self._scene, self._config
        table = self._table()
        if not table.objects:
            return ()
        distances = table.distances(robot.x, robot.y)
        camera = np.array([robot.x, robot.y, config.camera_height])
        fx, fy = heading_vector(heading)
        vectors = table.points - camera
        depth = vectors[:, 0] * fx + vectors[:, 1] * fy
        safe = np.where(depth > 1e-6, depth, 1.0)
        sideways = (vectors[:, 0] * fy - vectors[:, 1] * fx) / safe
        owner = np.repeat(np.arange(len(table.objects)), _POINTS_PER_OBJECT)
        inside = ((depth > 1e-6) & (np.abs(sideways) <= self._tan_h)
                  & (np.abs(vectors[:, 2] / safe) <= self._tan_v)
                  & (distances[owner] <= config.max_sighting_range))
        if not inside.any():
            return ()
        rays, owners = vectors[inside], owner[inside]
        lengths = np.linalg.norm(rays, axis=1)
        count = len(lengths)
        geomid = np.zeros(count, dtype=np.int32)
        hits = np.zeros(count, dtype=np.float64)
        mujoco.mj_multiRay(scene.model, scene.data, camera, (rays / lengths[:, None]).ravel(),
                           _SIGHT_GROUPS, 1, scene.robot_body, geomid, hits, None, count,
                           config.max_sighting_range + 5.0)
        hit_instance = np.where(geomid >= 0, scene.geom_instance[np.maximum(geomid, 0)], -1)
        seen = ((hits < 0) | (hit_instance == table.instances[owners])
                | (hits >= lengths - _OCCLUSION_TOLERANCE))
        visible = np.bincount(owners[seen], minlength=len(table.objects))
        sightings = []
        for index in np.flatnonzero(visible):
            obj = table.objects[index]
            cx, cy = table.centres[index]
            label, attributes = self._labels.get(obj.id, (None, ()))
            sightings.append(ObjectSighting(
                object_id=obj.id, category=obj.category, colour=obj.colour, name=obj.name,
                distance=round(float(distances[index]), 3),
                bearing=round(heading_difference(heading_of(cx - robot.x, cy - robot.y),
                                                 heading), 2),
                visible_fraction=round(int(visible[index]) / _POINTS_PER_OBJECT, 3),
                label=label, attributes=attributes, room=self._rooms.get(obj.id, ""),
                footprint=Footprint(obj.size[0], obj.size[1],
                                    round(heading_difference(obj.heading, heading), 2),
                                    obj.z, obj.size[2]),
            ))
        sightings.sort(key=lambda s: s.distance)
        return tuple(sightings)
