"""Procedural scenes for ``random:<seed>``: rooms, doorways, furniture, a free start pose.

Two floor plans: a grid of 2-4 rectangular rooms (3-6 m sides) joined by doorways, or a
corridor with rooms along one or both sides. Furniture comes from the object library. Every
scene is checked on the occupancy grid of :mod:`brainnav.sim.geometry`: solid footprints do
not overlap each other or the walls, the start is free, and every object has a free cell
within 1 m of its footprint that the robot can reach from the start; objects that fail are
re-sampled a few times and then dropped. The same seed always gives the same scene.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy import ndimage

from brainnav.errors import SceneError
from brainnav.sim.config import ROBOT_TURN_RADIUS
from brainnav.sim.geometry import object_goal_cells, occupancy_grid, rectangle_distance
from brainnav.sim.layout import PlacedObject, place_object, resolve
from brainnav.sim.library import CATEGORIES
from brainnav.sim.schema import Area, AreaCategory, Door, Room, SceneObject, SceneSpec, Side, Start

WALL = 0.1  # wall thickness (the schema's default)
HALF_WALL = WALL / 2
REACH_RADIUS = 1.0  # a target counts as reachable from within this distance of its footprint
DOOR_KEEPOUT_DEPTH = 0.9  # nothing solid stands this close in front of / behind a doorway
DOOR_KEEPOUT_SIDE = 0.3
START_KEEPOUT = 0.7
SOLID_GAP = 0.5  # between solid pieces, so the robot can usually pass between them
THIN_GAP = 0.05  # between a table and its chairs, or anything and a window
MAX_TRIES = 30  # per object
MAX_SCENE_TRIES = 10

ROOM_NAMES = ("office", "kitchen", "meeting room", "storage room", "lounge", "laboratory",
              "library", "workshop", "classroom", "reception")
PALETTE: dict[str, tuple[str, ...]] = {
    "chair": ("blue", "red", "grey", "black", "green", "orange", "yellow"),
    "table": ("wood", "white", "brown", "grey"),
    "trash_can": ("blue", "green", "red", "yellow", "grey", "black", "orange"),
    "plant": ("green", "dark_green"),
    "flowerpot": ("terracotta", "white", "blue", "red"),
    "cabinet": ("grey", "white", "wood", "blue", "light_grey"),
    "box": ("cardboard", "brown", "beige"),
    "bookshelf": ("wood", "brown", "white"),
    "sofa": ("dark_grey", "blue", "red", "green", "beige"),
    "window": ("white", "grey"),
    "door": ("brown", "wood", "grey", "blue", "red"),
    "whiteboard": ("grey", "white"),
}
REQUIRED = ("trash_can", "chair", "table", "cabinet", "plant")
AGAINST = ("cabinet", "bookshelf", "sofa")  # free-standing, but backed up against a wall
EXTRA = ("trash_can", "chair", "box", "plant", "cabinet", "bookshelf", "sofa", "table",
         "whiteboard")
# heading that faces into the space from each side's wall
INWARD = {"south": 0.0, "east": 270.0, "north": 180.0, "west": 90.0}

Rect = tuple[float, float, float, float]  # xmin, ymin, xmax, ymax


@dataclass
class _Space:
    """A room or the corridor: its interior (between the walls' faces)."""

    name: str
    category: AreaCategory
    rect: Rect  # the room's own outline (wall centre lines)

    @property
    def interior(self) -> Rect:
        x0, y0, x1, y1 = self.rect
        return (x0 + HALF_WALL, y0 + HALF_WALL, x1 - HALF_WALL, y1 - HALF_WALL)


@dataclass
class _Plan:
    kind: str
    rooms: list[Room]
    spaces: list[_Space]
    openings: list[tuple[str, float, float, float]]  # axis ('x' or 'y' const), line, a, b
    exterior: Rect
    keepouts: list[Rect] = field(default_factory=list)


def _r(value: float, step: float = 0.05) -> float:
    """Round to a tidy value, so the scene reads well as YAML."""
    return round(round(value / step) * step, 4)


# --------------------------------------------------------------------------- floor plans
def _grid_plan(rng: np.random.Generator) -> _Plan:
    shapes = [((1, 2), None), ((2, 1), None), ((1, 3), None), ((3, 1), None), ((2, 2), None),
              ((2, 2), int(rng.integers(4)))]
    (n_rows, n_cols), missing = shapes[int(rng.integers(len(shapes)))]
    widths = [_r(rng.uniform(3.0, 6.0)) for _ in range(n_cols)]
    depths = [_r(rng.uniform(3.0, 6.0)) for _ in range(n_rows)]
    xs = np.concatenate([[0.0], np.cumsum(widths)])
    ys = np.concatenate([[0.0], np.cumsum(depths)])
    cells = [(r, c) for r in range(n_rows) for c in range(n_cols)
             if missing is None or r * n_cols + c != missing]
    names = list(rng.permutation(ROOM_NAMES)[:len(cells)])
    # adjacent pairs: (lower/left cell, upper/right cell, side owned by the first)
    pairs: list[tuple[tuple[int, int], tuple[int, int], Side]]
    pairs = [((r, c), (r, c + 1), "east") for r, c in cells if (r, c + 1) in cells]
    pairs += [((r, c), (r + 1, c), "north") for r, c in cells if (r + 1, c) in cells]
    # a random spanning tree keeps every room reachable; a few extra doors make loops
    connected = {cells[int(rng.integers(len(cells)))]}
    doors: list[tuple[tuple[int, int], tuple[int, int], Side]] = []
    order = list(rng.permutation(len(pairs)))
    while len(connected) < len(cells):
        for index in order:
            a, b, side = pairs[index]
            if (a in connected) != (b in connected):
                doors.append(pairs[index])
                connected |= {a, b}
                break
    for index in order:
        if pairs[index] not in doors and rng.random() < 0.3:
            doors.append(pairs[index])

    door_specs: dict[tuple[int, int], list[Door]] = {cell: [] for cell in cells}
    openings: list[tuple[str, float, float, float]] = []
    for (r, c), _, side in doors:
        length = depths[r] if side == "east" else widths[c]
        width = _r(rng.uniform(0.9, 1.2))
        offset = _r(rng.uniform(width / 2 + 0.4, length - width / 2 - 0.4))
        door_specs[(r, c)].append(Door(side=side, offset=offset, width=width))
        if side == "east":
            openings.append(("x", float(xs[c + 1]), ys[r] + offset - width / 2,
                             ys[r] + offset + width / 2))
        else:
            openings.append(("y", float(ys[r + 1]), xs[c] + offset - width / 2,
                             xs[c] + offset + width / 2))
    rooms, spaces = [], []
    for (r, c), name in zip(cells, names, strict=True):
        open_sides: list[Side] = []
        if (r, c - 1) in cells:
            open_sides.append("west")  # the western neighbour's east wall stands there
        if (r - 1, c) in cells:
            open_sides.append("south")
        rooms.append(Room(name=str(name), x=float(xs[c]), y=float(ys[r]), width=widths[c],
                          depth=depths[r], doors=tuple(door_specs[(r, c)]),
                          open_sides=tuple(open_sides)))
        spaces.append(_Space(str(name), "room", (float(xs[c]), float(ys[r]),
                                                 float(xs[c + 1]), float(ys[r + 1]))))
    return _Plan("rooms", rooms, spaces, openings, (0.0, 0.0, float(xs[-1]), float(ys[-1])))


def _corridor_plan(rng: np.random.Generator) -> _Plan:
    splits = {2: [(2, 0), (1, 1)], 3: [(3, 0), (2, 1)], 4: [(2, 2), (3, 1)]}
    options = splits[int(rng.integers(2, 5))]
    n_north, n_south = options[int(rng.integers(len(options)))]
    north_widths = [_r(rng.uniform(3.0, 6.0)) for _ in range(n_north)]
    length = _r(sum(north_widths))
    south_widths: list[float] = []
    for _ in range(20):
        south_widths = [_r(rng.uniform(3.0, 6.0)) for _ in range(n_south)]
        if sum(south_widths) <= length + 1e-9:
            break
    else:
        south_widths = [3.0] * n_south
    corridor_width = _r(rng.uniform(1.6, 2.4))
    names = list(rng.permutation(ROOM_NAMES)[:n_north + n_south])
    corridor_doors: list[Door] = []
    openings: list[tuple[str, float, float, float]] = []
    rooms: list[Room] = []
    spaces: list[_Space] = []
    top = 0.0
    sides: tuple[tuple[Side, list[float]], ...] = (("north", north_widths),
                                                   ("south", south_widths))
    for side, widths in sides:
        if not widths:
            continue
        depth = _r(rng.uniform(3.0, 6.0))
        y = corridor_width if side == "north" else -depth
        top = max(top, corridor_width + depth) if side == "north" else top
        x = 0.0
        for index, width in enumerate(widths):
            name = str(names.pop())
            door_width = _r(rng.uniform(0.9, 1.2))
            at = _r(x + rng.uniform(door_width / 2 + 0.4, width - door_width / 2 - 0.4))
            corridor_doors.append(Door(side=side, offset=at, width=door_width))
            line = corridor_width if side == "north" else 0.0
            openings.append(("y", line, at - door_width / 2, at + door_width / 2))
            open_sides: list[Side] = ["south" if side == "north" else "north"]
            room_doors: list[Door] = []
            if index > 0:
                open_sides.append("west")
            if index + 1 < len(widths) and rng.random() < 0.3:
                # a connecting door to the next room along the corridor
                dw = _r(rng.uniform(0.9, 1.1))
                offset = _r(rng.uniform(dw / 2 + 0.4, depth - dw / 2 - 0.4))
                room_doors.append(Door(side="east", offset=offset, width=dw))
                openings.append(("x", x + width, y + offset - dw / 2, y + offset + dw / 2))
            rooms.append(Room(name=name, x=x, y=y, width=width, depth=depth,
                              doors=tuple(room_doors), open_sides=tuple(open_sides)))
            spaces.append(_Space(name, "room", (x, y, x + width, y + depth)))
            x = _r(x + width)
    corridor = Room(name="corridor", x=0.0, y=0.0, width=length, depth=corridor_width,
                    doors=tuple(corridor_doors))
    spaces.insert(0, _Space("corridor", "corridor", (0.0, 0.0, length, corridor_width)))
    bottom = min((s.rect[1] for s in spaces), default=0.0)
    return _Plan("corridor", [corridor, *rooms], spaces, openings, (0.0, bottom, length, top))


def _add_keepouts(plan: _Plan) -> None:
    for axis, line, a, b in plan.openings:
        lo, hi = a - DOOR_KEEPOUT_SIDE, b + DOOR_KEEPOUT_SIDE
        if axis == "x":
            plan.keepouts.append((line - DOOR_KEEPOUT_DEPTH, lo, line + DOOR_KEEPOUT_DEPTH, hi))
        else:
            plan.keepouts.append((lo, line - DOOR_KEEPOUT_DEPTH, hi, line + DOOR_KEEPOUT_DEPTH))


# ------------------------------------------------------------------------ placement tests
def _separated(a: np.ndarray, b: np.ndarray, gap: float) -> bool:
    """Whether two convex quads are at least ``gap`` apart along some separating axis."""
    for quad in (a, b):
        for index in range(4):
            edge = quad[(index + 1) % 4] - quad[index]
            norm = math.hypot(edge[0], edge[1])
            if norm < 1e-12:
                continue
            axis = np.array([-edge[1], edge[0]]) / norm
            pa, pb = a @ axis, b @ axis
            if pa.min() - pb.max() >= gap or pb.min() - pa.max() >= gap:
                return True
    return False


def _box_quad(rect: Rect) -> np.ndarray:
    x0, y0, x1, y1 = rect
    return np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]])


def _inside(quad: np.ndarray, rect: Rect, tolerance: float = 1e-6) -> bool:
    x0, y0, x1, y1 = rect
    return bool(quad[:, 0].min() >= x0 - tolerance and quad[:, 0].max() <= x1 + tolerance
                and quad[:, 1].min() >= y0 - tolerance and quad[:, 1].max() <= y1 + tolerance)


@dataclass
class _Furnisher:
    plan: _Plan
    rng: np.random.Generator
    start: tuple[float, float]
    objects: list[SceneObject] = field(default_factory=list)
    placed: list[PlacedObject] = field(default_factory=list)
    counters: dict[str, int] = field(default_factory=dict)
    used_colours: dict[str, set[str]] = field(default_factory=dict)

    def new_id(self, category: str) -> str:
        """The next free id of a category (taken only once the object is placed)."""
        number = self.counters.get(category, 0) + 1
        ids = {o.id for o in self.objects}
        while f"{category.replace('_', '-')}-{number}" in ids:
            number += 1
        return f"{category.replace('_', '-')}-{number}"

    def colour(self, category: str) -> str:
        palette = PALETTE.get(category, (CATEGORIES[category].colour,))
        used = self.used_colours.setdefault(category, set())
        fresh = [c for c in palette if c not in used] or list(palette)
        choice = fresh[int(self.rng.integers(len(fresh)))]
        used.add(choice)
        return choice

    def fits(self, obj: PlacedObject, space: _Space, partner: str | None = None) -> bool:
        quad = obj.footprint()
        if not _inside(quad, space.interior):
            return False
        if obj.solid:
            if float(rectangle_distance(np.array([self.start]), quad)[0]) < START_KEEPOUT:
                return False
            for keepout in self.plan.keepouts:
                if not _separated(quad, _box_quad(keepout), 1e-6):
                    return False
        for other in self.placed:
            if other.z > 0.0:
                continue  # things on tables sit inside their table's footprint
            both_solid = obj.solid and other.solid
            gap = THIN_GAP if (not both_solid or other.id == partner) else SOLID_GAP
            if not _separated(quad, other.footprint(), gap):
                return False
        return True

    def add(self, obj: SceneObject, space: _Space, partner: str | None = None) -> bool:
        placed = place_object(obj, len(self.objects))
        if not self.fits(placed, space, partner):
            return False
        self.objects.append(obj)
        self.placed.append(placed)
        self.counters[obj.category] = self.counters.get(obj.category, 0) + 1
        return True

    def remove(self, object_id: str) -> None:
        """Drop an object and anything standing on it."""
        gone = {object_id} | {o.id for o in self.objects if o.placed_on == object_id}
        keep = [i for i, o in enumerate(self.objects) if o.id not in gone]
        self.objects = [self.objects[i] for i in keep]
        self.placed = [self.placed[i] for i in keep]

    # ------------------------------------------------------------ one object of a kind
    def _wall_pose(self, space: _Space, depth_offset: float, width: float,
                   exterior: bool = False) -> tuple[float, float, float, str] | None:
        """A pose against a random wall of the space, clear of its openings (and, with
        ``exterior``, on an outside wall: doors and windows lead out of the building)."""
        x0, y0, x1, y1 = space.interior
        side = ("north", "south", "east", "west")[int(self.rng.integers(4))]
        along_lo, along_hi = (x0, x1) if side in ("north", "south") else (y0, y1)
        margin = width / 2 + 0.05
        if along_hi - along_lo < 2 * margin:
            return None
        along = float(self.rng.uniform(along_lo + margin, along_hi - margin))
        line = {"north": y1 + HALF_WALL, "south": y0 - HALF_WALL,
                "east": x1 + HALF_WALL, "west": x0 - HALF_WALL}[side]
        axis = "y" if side in ("north", "south") else "x"
        for o_axis, o_line, a, b in self.plan.openings:
            if (o_axis == axis and abs(o_line - line) < 1e-6
                    and a - 0.15 < along + width / 2 and along - width / 2 < b + 0.15):
                return None  # would stand in (or hang over) a doorway
        face = {"north": y1, "south": y0, "east": x1, "west": x0}[side]
        inward = {"north": -1.0, "south": 1.0, "east": -1.0, "west": 1.0}[side]
        if exterior:
            outside = line - inward * 0.3
            probe = (along, outside) if axis == "y" else (outside, along)
            for other in self.plan.spaces:
                ox0, oy0, ox1, oy1 = other.rect
                if ox0 < probe[0] < ox1 and oy0 < probe[1] < oy1:
                    return None
        offset = face + inward * depth_offset
        if side in ("north", "south"):
            return _r(along, 0.01), _r(offset, 0.01), INWARD[side], side
        return _r(offset, 0.01), _r(along, 0.01), INWARD[side], side

    def place(self, category: str, space: _Space, name: str | None = None) -> bool:
        """Try to place one object of a category (with its companions) in a space."""
        return any(self._try(category, space, name) for _ in range(MAX_TRIES))

    def _try(self, category: str, space: _Space, name: str | None) -> bool:
        rng = self.rng
        kind = CATEGORIES[category]
        w, d, _ = kind.size
        x0, y0, x1, y1 = space.interior
        if kind.against_wall:
            pose = self._wall_pose(space, 0.0, w, exterior=category in ("door", "window"))
            if pose is None:
                return False
            x, y, heading, _ = pose
        elif category in AGAINST:
            pose = self._wall_pose(space, d / 2 + 0.03, w)
            if pose is None:
                return False
            x, y, heading, _ = pose
        elif category == "plant" and rng.random() < 0.6:
            # plants like corners
            cx = x0 + w / 2 + 0.1 if rng.random() < 0.5 else x1 - w / 2 - 0.1
            cy = y0 + d / 2 + 0.1 if rng.random() < 0.5 else y1 - d / 2 - 0.1
            x, y, heading = _r(cx, 0.01), _r(cy, 0.01), float(rng.integers(0, 360))
        else:
            reach = math.hypot(w, d) / 2 + 0.05
            if x1 - x0 < 2 * reach or y1 - y0 < 2 * reach:
                return False
            x = _r(rng.uniform(x0 + reach, x1 - reach), 0.01)
            y = _r(rng.uniform(y0 + reach, y1 - reach), 0.01)
            if category == "table":
                heading = float(rng.choice([0.0, 90.0]))
            elif category == "box":
                heading = float(rng.choice([0.0, 90.0]) + rng.uniform(-20, 20))
            else:
                heading = float(rng.integers(0, 360))
            heading = _r(heading, 1.0)
        obj = SceneObject(id=self.new_id(category), category=category,
                          colour=self.colour(category), name=name, x=x, y=y, heading=heading)
        if not self.add(obj, space):
            return False
        if category == "table":
            self._furnish_table(obj, space)
        return True

    def _furnish_table(self, table: SceneObject, space: _Space) -> None:
        rng = self.rng
        kind = CATEGORIES["table"]
        rad = math.radians(table.heading)
        fx, fy = math.sin(rad), math.cos(rad)  # the table's front; its right is (fy, -fx)
        if rng.random() < 0.65:
            right, front = float(rng.uniform(-0.35, 0.35)), float(rng.uniform(-0.1, 0.1))
            pot = SceneObject(id=self.new_id("flowerpot"), category="flowerpot",
                              colour=self.colour("flowerpot"),
                              x=_r(table.x + right * fy + front * fx, 0.01),
                              y=_r(table.y - right * fx + front * fy, 0.01), placed_on=table.id)
            # it stands on the table, inside the table's footprint: no floor checks
            self.objects.append(pot)
            self.placed.append(place_object(pot, len(self.objects), elevation=kind.size[2]))
            self.counters["flowerpot"] = self.counters.get("flowerpot", 0) + 1
        chair_depth = CATEGORIES["chair"].size[1]
        sides = [1.0, -1.0] if rng.random() < 0.5 else [-1.0, 1.0]
        for sign in sides[: int(rng.integers(1, 3))]:
            # a chair at a long side of the table, facing it
            distance = kind.size[1] / 2 + chair_depth / 2 + 0.08
            shift = float(rng.uniform(-0.3, 0.3))
            x = table.x + sign * fx * distance + fy * shift
            y = table.y + sign * fy * distance - fx * shift
            heading = table.heading + (180.0 if sign > 0 else 0.0)
            chair = SceneObject(id=self.new_id("chair"), category="chair",
                                colour=self.colour("chair"), x=_r(x, 0.01), y=_r(y, 0.01),
                                heading=_r(heading % 360.0, 1.0))
            self.add(chair, space, partner=table.id)


# --------------------------------------------------------------------------- validation
def _unreachable(spec: SceneSpec) -> list[str] | None:
    """Ids of objects the robot cannot get within 1 m of from the start; None if the start is
    not free. Uses 4-connected components of the free cells: stricter than the planner's
    8-connected graph, so whatever passes here is reachable there too."""
    layout = resolve(spec)
    grid = occupancy_grid(layout)
    labels, _ = ndimage.label(grid.free)
    row, col = grid.world_to_cell(spec.start.x, spec.start.y)
    if not grid.inside(row, col) or grid.blocked[row, col]:
        return None
    home = labels[row, col]
    failed = []
    for obj in layout.objects:
        cells = object_goal_cells(grid, obj, REACH_RADIUS)
        if len(cells) == 0 or not (labels[cells[:, 0], cells[:, 1]] == home).any():
            failed.append(obj.id)
    return failed


def _build(plan: _Plan, furnisher: _Furnisher, seed: int, heading: float) -> SceneSpec:
    areas = tuple(Area(name=s.name, category=s.category, x=s.rect[0], y=s.rect[1],
                       width=_r(s.rect[2] - s.rect[0]), depth=_r(s.rect[3] - s.rect[1]))
                  for s in plan.spaces)
    room_count = sum(1 for s in plan.spaces if s.category == "room")
    layout = "a corridor with rooms along it" if plan.kind == "corridor" else "rooms"
    return SceneSpec(
        name=f"random:{seed}",
        description=f"Procedural scene (seed {seed}): {room_count} rooms, {layout}",
        start=Start(x=furnisher.start[0], y=furnisher.start[1], heading=heading),
        rooms=tuple(plan.rooms),
        objects=tuple(furnisher.objects),
        areas=areas,
    )


def _start_point(plan: _Plan, rng: np.random.Generator) -> tuple[float, float]:
    rooms = [s for s in plan.spaces if s.category == "room"]
    space = rooms[int(rng.integers(len(rooms)))]
    x0, y0, x1, y1 = space.interior
    keep = ROBOT_TURN_RADIUS + 0.6
    for _ in range(50):
        point = (_r(rng.uniform(x0 + keep, x1 - keep), 0.01),
                 _r(rng.uniform(y0 + keep, y1 - keep), 0.01))
        inside_keepout = any(k[0] <= point[0] <= k[2] and k[1] <= point[1] <= k[3]
                             for k in plan.keepouts)
        if not inside_keepout:
            return point
    return (_r((x0 + x1) / 2, 0.01), _r((y0 + y1) / 2, 0.01))


def _attempt(rng: np.random.Generator, seed: int) -> SceneSpec | None:
    plan = _corridor_plan(rng) if rng.random() < 0.4 else _grid_plan(rng)
    _add_keepouts(plan)
    start = _start_point(plan, rng)
    furnisher = _Furnisher(plan, rng, start)
    rooms = [s for s in plan.spaces if s.category == "room"]
    def random_room() -> _Space:
        return rooms[int(rng.integers(len(rooms)))]

    # landmarks first, while the walls are still bare
    for category, name in (("door", "main door"), ("window", None)):
        # every room here has an outside wall; a few tries find it
        furnisher.place(category, random_room(), name)
    wanted: list[tuple[str, _Space]] = [(category, random_room()) for category in REQUIRED]
    for space in rooms:
        for _ in range(int(rng.integers(1, 4))):
            wanted.append((EXTRA[int(rng.integers(len(EXTRA)))], space))
    corridor = [s for s in plan.spaces if s.category == "corridor"]
    for space in corridor:
        for category in ("plant", "trash_can", "box"):
            if rng.random() < 0.5:
                wanted.append((category, space))
    for category, space in wanted:
        if not furnisher.place(category, space):
            # a crowded room: anywhere else will do
            furnisher.place(category, random_room())

    heading = _r(float(rng.uniform(0.0, 360.0)), 1.0) % 360.0
    spec = _build(plan, furnisher, seed, heading)
    failed = _unreachable(spec)
    if failed is None:
        return None
    if failed:
        categories = [o.category for o in furnisher.objects if o.id in failed
                      and o.placed_on is None]
        for object_id in failed:
            furnisher.remove(object_id)
        # put back what was lost, one at a time, keeping only placements that leave every
        # object (old and new) reachable
        for category in categories:
            for _ in range(4):
                before = (list(furnisher.objects), list(furnisher.placed))
                if not furnisher.place(category, random_room()):
                    continue
                candidate = _build(plan, furnisher, seed, heading)
                if _unreachable(candidate) == []:
                    break
                furnisher.objects, furnisher.placed = before
        spec = _build(plan, furnisher, seed, heading)
        if _unreachable(spec) != []:
            return None
    present = {o.category for o in spec.objects}
    if len(spec.objects) < 6 or not set(REQUIRED) <= present:
        return None
    return spec


def generate_scene(seed: int) -> SceneSpec:
    """The scene ``random:<seed>``: deterministic in the seed, valid and fully reachable."""
    rng = np.random.default_rng(seed)
    for _ in range(MAX_SCENE_TRIES):
        spec = _attempt(rng, seed)
        if spec is not None:
            return spec
    raise SceneError(f"random:{seed}: could not generate a valid scene")
