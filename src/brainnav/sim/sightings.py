"""Ground-truth object lists per view: what a perfect vision model would report.

Visibility is measured with rays, not extra render passes: each object carries a 3x3x3 grid
of sample points inside its bounding box; a point counts as seen when it lies in the camera's
frustum and the first surface on the ray towards it is the object itself (or nothing before
the point). The visible fraction is the share of the object's points seen.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from brainnav.sim._mujoco import mujoco
from brainnav.sim.config import SimConfig
from brainnav.sim.layout import PlacedObject
from brainnav.types import ObjectSighting, Pose, heading_difference, heading_of, heading_vector

if TYPE_CHECKING:
    from brainnav.sim.world import SimWorld

_SIGHT_GROUPS = np.array([1, 1, 0, 0, 0, 0], dtype=np.uint8)  # object visuals and walls
_GRID = np.array([-0.35, 0.0, 0.35])
_HEIGHTS = np.array([0.15, 0.5, 0.85])
_OCCLUSION_TOLERANCE = 0.03  # metres


def footprint_distance(obj: PlacedObject, x: float, y: float) -> float:
    """Distance from a point to the nearest point of an object's footprint (0 inside)."""
    cx, cy = obj.footprint_centre()
    fx, fy = heading_vector(obj.heading)
    dx, dy = x - cx, y - cy
    along_right, along_front = dx * fy - dy * fx, dx * fx + dy * fy
    ox = max(abs(along_right) - obj.size[0] / 2, 0.0)
    oy = max(abs(along_front) - obj.size[1] / 2, 0.0)
    return math.hypot(ox, oy)


def sample_points(obj: PlacedObject) -> np.ndarray:
    """The object's 27 sample points in the world, (27, 3)."""
    cx, cy = obj.footprint_centre()
    fx, fy = heading_vector(obj.heading)
    w, d, h = obj.size
    gx, gy, gz = np.meshgrid(_GRID * w, _GRID * d, obj.z + _HEIGHTS * h, indexing="ij")
    gx, gy, gz = gx.ravel(), gy.ravel(), gz.ravel()
    # local x is the object's right (fy, -fx), local y its front (fx, fy)
    return np.stack([cx + gx * fy + gy * fx, cy - gx * fx + gy * fy, gz], axis=1)


class SightingModel:
    def __init__(self, world: SimWorld, config: SimConfig) -> None:
        self._world = world
        self._config = config
        self._static_points = {obj.id: sample_points(obj) for obj in world.layout.objects}
        self._index = {name: i for i, name in enumerate(world.instance_names)}
        self._tan_h = math.tan(math.radians(config.hfov / 2))
        self._tan_v = math.tan(math.radians(config.vfov / 2))

    def _points(self, obj: PlacedObject) -> np.ndarray:
        if obj.dynamic:
            return sample_points(obj)
        return self._static_points[obj.id]

    def sightings(self, robot: Pose, heading: float) -> tuple[ObjectSighting, ...]:
        """Objects seen by a camera at the robot's position looking along a world heading."""
        world, config = self._world, self._config
        camera = np.array([robot.x, robot.y, config.camera_height])
        fx, fy = heading_vector(heading)
        forward, right = np.array([fx, fy, 0.0]), np.array([fy, -fx, 0.0])
        candidates: list[tuple[PlacedObject, np.ndarray, float]] = []
        for obj in world.objects():
            distance = footprint_distance(obj, robot.x, robot.y)
            if distance > config.max_sighting_range:
                continue
            vectors = self._points(obj) - camera
            depth = vectors @ forward
            safe = np.where(depth > 1e-6, depth, 1.0)
            inside = ((depth > 1e-6) & (np.abs(vectors @ right / safe) <= self._tan_h)
                      & (np.abs(vectors[:, 2] / safe) <= self._tan_v))
            if inside.any():
                candidates.append((obj, vectors[inside], distance))
        if not candidates:
            return ()
        vectors = np.concatenate([vec for _, vec, _ in candidates])
        lengths = np.linalg.norm(vectors, axis=1)
        directions = (vectors / lengths[:, None]).ravel()
        count = len(lengths)
        geomid = np.zeros(count, dtype=np.int32)
        hits = np.zeros(count, dtype=np.float64)
        mujoco.mj_multiRay(world.model, world.data, camera, directions, _SIGHT_GROUPS, 1,
                           world._robot_body, geomid, hits, None, count,
                           config.max_sighting_range + 5.0)
        instances = np.where(geomid >= 0, world.geom_instance[np.maximum(geomid, 0)], -1)
        sightings = []
        cursor = 0
        for obj, vec, distance in candidates:
            n = len(vec)
            hit, length, inst = hits[cursor:cursor + n], lengths[cursor:cursor + n], \
                instances[cursor:cursor + n]
            cursor += n
            seen = (hit < 0) | (inst == self._index[obj.id]) | (
                hit >= length - _OCCLUSION_TOLERANCE)
            visible = int(seen.sum())
            if visible == 0:
                continue
            cx, cy = obj.footprint_centre()
            sightings.append(ObjectSighting(
                object_id=obj.id,
                category=obj.category,
                colour=obj.colour,
                name=obj.name,
                distance=round(distance, 3),
                bearing=round(heading_difference(heading_of(cx - robot.x, cy - robot.y),
                                                 heading), 2),
                visible_fraction=round(visible / len(_GRID) ** 2 / len(_HEIGHTS), 3),
            ))
        sightings.sort(key=lambda s: s.distance)
        return tuple(sightings)
