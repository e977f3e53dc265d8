"""Where an obstacle that appears ahead of the robot lands: in its way, never sealing a room.

An avoidance task drops a box one metre ahead of the robot at its second step, to make it go
round. Dropped into the only doorway of the room the robot stood in, the box shut it in: no
agent could reach a target outside, while the oracle, which plans where the box will fall,
never met it there (val-avoidance-003 and -007 lost 77 and 34 m² of floor to the box; a person
putting a box down in front of a robot would not close the door with it). So the box lands at
the distance ahead nearest the one asked for at which it overlaps no wall or furniture and cuts
no floor off from the robot beyond what its own footprint covers; where no such distance is
within MAX_SHIFT, it lands as asked. The simulator (:class:`brainnav.scene.movers.Appearing`)
and the oracle's lattice (:mod:`brainnav.tasks.lattice`) both place it here, so they agree.
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage

from brainnav.geometry import rectangle_distance
from brainnav.scene.layout import Layout, PlacedObject
from brainnav.scene.occupancy import OccupancyGrid, occupancy_grid
from brainnav.types import Pose

#: Metres per cell of the grids the landing is judged on: a doorway is 0.8-1.1 m wide.
RESOLUTION = 0.1
#: Metres between the distances ahead that are tried, and how far from the asked one they go.
SHIFT = 0.25
MAX_SHIFT = 1.0
#: Never nearer than this (metres, centre to centre): the box would land on the robot.
NEAREST = 0.6
#: Floor (m²) the box may cut off beyond its own footprint: rasterising noise, not a room.
SEALED_AREA = 1.0


def distances_to_try(asked: float) -> list[float]:
    """The asked distance first, then alternately farther and nearer by SHIFT."""
    found = [asked]
    for k in range(1, round(MAX_SHIFT / SHIFT) + 1):
        found += [asked + k * SHIFT, asked - k * SHIFT]
    return [d for d in found if d >= NEAREST]


class ObstacleLanding:
    """Chooses where an ``ahead`` obstacle lands in one layout (its grids built once)."""

    def __init__(self, layout: Layout) -> None:
        self.layout = layout
        self._free: OccupancyGrid | None = None  # where the robot can stand and turn
        self._solid: OccupancyGrid | None = None  # walls and furniture themselves
        self._centres: np.ndarray | None = None  # the grids' cell centres, (rows * cols, 2)
        self._regions: np.ndarray | None = None  # the free grid's connected regions

    def pose(self, body: PlacedObject, ahead: float, robot: Pose) -> Pose:
        """Where ``body`` lands for a robot at ``robot`` asked to drop it ``ahead`` metres in
        front, facing the robot."""
        for distance in distances_to_try(ahead):
            at = robot.moved(distance)
            landed = Pose(at.x, at.y, robot.heading + 180.0)
            if self.fits(body, landed, robot):
                return landed
        at = robot.moved(ahead)
        return Pose(at.x, at.y, robot.heading + 180.0)

    def fits(self, body: PlacedObject, landed: Pose, robot: Pose) -> bool:
        """Whether ``body`` at ``landed`` overlaps nothing and seals nothing off from
        ``robot``."""
        free, solid = self._grids()
        assert self._centres is not None and self._regions is not None
        footprint = body.footprint(landed.x, landed.y, landed.heading)
        gap = rectangle_distance(self._centres, footprint).reshape(free.shape)
        if (solid.blocked & (gap <= 0.0)).any():
            return False  # on a wall or a piece of furniture
        covered = gap <= free.inflation
        start = free.nearest_free_cell(robot.x, robot.y)
        if start is None:
            return True
        before = self._regions == self._regions[start]
        regions = _regions(free.free & ~covered)
        after = regions == regions[start] if regions[start] else np.zeros_like(before)
        lost = (before & ~after & ~covered).sum() * free.resolution ** 2
        return float(lost) <= SEALED_AREA

    def _grids(self) -> tuple[OccupancyGrid, OccupancyGrid]:
        if self._free is None or self._solid is None:
            self._free = occupancy_grid(self.layout, RESOLUTION)
            self._solid = occupancy_grid(self.layout, RESOLUTION, inflation=0.0,
                                         margin=self._free_margin())
            self._centres = _centres(self._free)
            self._regions = _regions(self._free.free)
        return self._free, self._solid

    def _free_margin(self) -> float:
        # the solid grid must line up cell for cell with the free one
        assert self._free is not None
        return self.layout.bounds[0] - self._free.origin[0]


def _centres(grid: OccupancyGrid) -> np.ndarray:
    rows, cols = grid.shape
    xs = grid.origin[0] + (np.arange(cols) + 0.5) * grid.resolution
    ys = grid.origin[1] + (np.arange(rows) + 0.5) * grid.resolution
    gx, gy = np.meshgrid(xs, ys)
    return np.stack([gx.ravel(), gy.ravel()], axis=1)


def _regions(free: np.ndarray) -> np.ndarray:
    """The connected regions of free cells (8-connected, as the occupancy paths are): a label
    per cell, 0 where blocked."""
    labels, _ = ndimage.label(free, structure=np.ones((3, 3), dtype=bool))
    return labels
