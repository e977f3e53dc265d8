"""Furnishing a floor plan from the whole object library.

What stands in a room follows its type (:data:`AFFINITY`: a kitchen gets a fridge, a sink,
a microwave on a table; an office desks, chairs, a monitor, a printer; a corridor a fire
extinguisher, a bench, a water dispenser). The table may name kinds the library does not
have: the kinds come from :data:`brainnav.scene.library.objects.CATEGORIES` at run time and missing
ones are skipped, so a bigger library furnishes richer buildings without a change here. Each
building also gets a few kinds drawn from the whole library, whatever the rooms' types.

How a kind stands (:data:`MOUNTING`): flat on a wall (the library's ``against_wall``), backed
up against a wall, in a corner, on a table, or free on the floor. Placement keeps solid
footprints apart from each other, the walls, the doorways' keep-outs and the start.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from brainnav.scene.building_plan import HALF_WALL, Plan, Space
from brainnav.scene.layout import PlacedObject, place_object
from brainnav.scene.library.objects import CATEGORIES
from brainnav.scene.occupancy import rectangle_distance
from brainnav.scene.schema import SceneObject

START_KEEPOUT = 0.7
SOLID_GAP = 0.5  # between solid pieces, so the robot can usually pass between them
THIN_GAP = 0.05  # between a table and its chairs, or anything and a window
MAX_TRIES = 30  # per object

#: What a room of each type holds, most characteristic first (kinds may be missing).
AFFINITY: dict[str, tuple[str, ...]] = {
    "office": ("table", "chair", "monitor", "cabinet", "printer", "desk_lamp", "lamp",
               "trash_can", "bookshelf", "laptop", "plant", "coat_rack", "radiator",
               "notice_board", "clock", "box"),
    "kitchen": ("fridge", "sink", "microwave", "table", "chair", "oven", "trash_can",
                "dishwasher", "water_dispenser", "cabinet", "clock", "plant"),
    "meeting room": ("table", "chair", "whiteboard", "tv", "monitor", "plant", "clock",
                     "chair_row", "laptop", "trash_can"),
    "storage room": ("box", "cabinet", "bookshelf", "suitcase", "umbrella_stand", "bicycle",
                     "trash_can", "backpack", "filing_box"),
    "lounge": ("sofa", "tv", "lamp", "tall_plant", "potted_tree", "table", "bookshelf",
               "piano", "coat_rack", "clock", "plant"),
    "laboratory": ("table", "chair", "cabinet", "sink", "monitor", "box", "fire_extinguisher",
                   "trash_can", "whiteboard", "laptop", "fridge"),
    "library": ("bookshelf", "table", "chair", "lamp", "sofa", "desk_lamp", "plant", "clock",
                "cactus"),
    "workshop": ("table", "box", "cabinet", "bicycle", "trash_can", "fire_extinguisher",
                 "radiator", "backpack", "chair"),
    "classroom": ("chair_row", "whiteboard", "table", "chair", "clock", "trash_can", "tv",
                  "backpack", "notice_board", "plant"),
    "reception": ("sofa", "table", "plant", "coat_rack", "umbrella_stand", "water_dispenser",
                  "sign", "tall_plant", "lamp", "clock", "chair", "suitcase"),
    "copy room": ("copier", "printer", "cabinet", "box", "trash_can", "notice_board", "table"),
    "break room": ("vending_machine", "water_dispenser", "microwave", "table", "chair", "sofa",
                   "fridge", "trash_can", "cactus", "tv"),
    "washroom": ("sink", "toilet", "trash_can", "wet_floor_sign", "radiator", "plant"),
    "bedroom": ("bed", "lamp", "cabinet", "table", "desk_lamp", "chair", "plant", "clock",
                "suitcase", "radiator"),
    "corridor": ("fire_extinguisher", "wall_sign", "bench", "water_dispenser", "elevator",
                 "sign", "notice_board", "plant", "tall_plant", "trash_can", "radiator",
                 "clock", "vending_machine", "cactus", "umbrella_stand", "potted_tree",
                 "wet_floor_sign"),
}
Mounting = Literal["wall", "backed", "corner", "table_top", "floor"]
#: How a kind stands; kinds not named here: "wall" when the library draws them against a
#: wall, else "backed" for flat tall things, else "floor".
MOUNTING: dict[str, Mounting] = {
    "cabinet": "backed", "bookshelf": "backed", "sofa": "backed", "fridge": "backed",
    "vending_machine": "backed", "copier": "backed", "water_dispenser": "backed",
    "oven": "backed", "dishwasher": "backed", "piano": "backed", "bed": "backed",
    "bench": "backed", "tv": "backed", "filing_box": "backed", "bicycle": "backed",
    "sign": "backed",
    "plant": "corner", "tall_plant": "corner", "potted_tree": "corner", "cactus": "corner",
    "coat_rack": "corner", "lamp": "corner", "umbrella_stand": "corner",
    "monitor": "table_top", "laptop": "table_top", "microwave": "table_top",
    "printer": "table_top", "desk_lamp": "table_top", "flowerpot": "table_top",
    "table": "floor", "chair": "floor", "box": "floor", "trash_can": "floor",
    "backpack": "floor", "chair_row": "floor", "suitcase": "floor", "wet_floor_sign": "floor",
}
#: Never furnished: people walk (events), a staircase needs a stairwell, floor markings
#: belong where corridors meet; a desk only in hand-written scenes (an office's desks are
#: its tables, and a new kind among the random picks would refurnish every building, val's
#: and test's with their tasks).
NOT_FURNITURE = frozenset({"person", "staircase", "intersection", "door", "window", "desk"})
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
    "printer": ("light_grey", "white", "dark_grey"),
    "copier": ("light_grey", "white"),
    "monitor": ("black", "dark_grey"),
    "laptop": ("dark_grey", "metal", "black"),
    "lamp": ("beige", "white", "black"),
    "desk_lamp": ("black", "white", "red"),
    "sign": ("blue", "green", "red"),
    "wall_sign": ("green", "blue", "red"),
    "vending_machine": ("red", "blue", "black"),
    "coat_rack": ("wood", "black"),
    "umbrella_stand": ("black", "grey", "red"),
    "bench": ("wood", "grey", "brown"),
    "bicycle": ("blue", "red", "black", "green", "yellow"),
    "suitcase": ("dark_grey", "blue", "red", "black"),
    "fridge": ("white", "metal"),
    "microwave": ("white", "black", "metal"),
    "bed": ("blue", "white", "grey", "beige"),
    "piano": ("black", "wood"),
}
#: What a sign pointing to a room says (other rooms: their type, capitalised).
SIGN_TEXT = {"washroom": "Toilets", "copy room": "Copy room", "break room": "Break room",
             "meeting room": "Meeting room", "storage room": "Storage"}
# heading that faces into the space from each side's wall
INWARD = {"south": 0.0, "east": 270.0, "north": 180.0, "west": 90.0}


def available(kinds: tuple[str, ...] | list[str]) -> list[str]:
    """The kinds of a list the library has (the rest are skipped)."""
    return [k for k in kinds if k in CATEGORIES]


def mounting(category: str) -> Mounting:
    kind = CATEGORIES[category]
    if kind.against_wall:
        return "wall"
    if category in MOUNTING:
        return MOUNTING[category]
    _, depth, height = kind.size
    return "backed" if depth <= 0.6 and height >= 1.0 else "floor"


def furniture_kinds() -> list[str]:
    """Every library kind a building may be furnished with."""
    return [k for k in CATEGORIES if k not in NOT_FURNITURE]


def tidy(value: float, step: float = 0.01) -> float:
    return round(round(value / step) * step, 4)


# ------------------------------------------------------------------------ placement tests
def separated(a: np.ndarray, b: np.ndarray, gap: float) -> bool:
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


def _box_quad(rect: tuple[float, float, float, float]) -> np.ndarray:
    x0, y0, x1, y1 = rect
    return np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]])


def _inside(quad: np.ndarray, rect: tuple[float, float, float, float],
            tolerance: float = 1e-6) -> bool:
    x0, y0, x1, y1 = rect
    return bool(quad[:, 0].min() >= x0 - tolerance and quad[:, 0].max() <= x1 + tolerance
                and quad[:, 1].min() >= y0 - tolerance and quad[:, 1].max() <= y1 + tolerance)


@dataclass
class Furnisher:
    plan: Plan
    rng: np.random.Generator
    start: tuple[float, float]
    objects: list[SceneObject] = field(default_factory=list)
    placed: list[PlacedObject] = field(default_factory=list)
    used_colours: dict[str, set[str]] = field(default_factory=dict)
    table_slots: dict[str, list[float]] = field(default_factory=dict)  # free offsets on tables
    footprints: dict[PlacedObject, tuple[np.ndarray, np.ndarray]] = field(default_factory=dict)

    def new_id(self, category: str) -> str:
        """The next free id of a category."""
        ids = {o.id for o in self.objects}
        number = 1
        while f"{category.replace('_', '-')}-{number}" in ids:
            number += 1
        return f"{category.replace('_', '-')}-{number}"

    def colour(self, category: str) -> str:
        kind = CATEGORIES[category]
        palette = (tuple(getattr(kind, "palette", ()) or ()) or PALETTE.get(category)
                   or (kind.colour,))
        used = self.used_colours.setdefault(category, set())
        fresh = [c for c in palette if c not in used] or list(palette)
        choice = fresh[int(self.rng.integers(len(fresh)))]
        used.add(choice)
        return choice

    def _footprint(self, obj: PlacedObject) -> tuple[np.ndarray, np.ndarray]:
        """An object's footprint and its bounding box (lo, hi), computed once."""
        cached = self.footprints.get(obj)  # by value: ids come back after a removal
        if cached is None:
            quad = obj.footprint()
            cached = (quad, np.concatenate([quad.min(axis=0), quad.max(axis=0)]))
            self.footprints[obj] = cached
        return cached

    def fits(self, obj: PlacedObject, space: Space, partner: str | None = None) -> bool:
        quad = obj.footprint()
        if not _inside(quad, space.interior):
            return False
        box = np.concatenate([quad.min(axis=0), quad.max(axis=0)])

        def apart(other: np.ndarray, gap: float) -> bool:
            # bounding boxes this far apart need no exact test (most pairs, cheaply)
            return bool(other[0] - box[2] >= gap or box[0] - other[2] >= gap
                        or other[1] - box[3] >= gap or box[1] - other[3] >= gap)

        if obj.solid:
            if float(rectangle_distance(np.array([self.start]), quad)[0]) < START_KEEPOUT:
                return False
            for keepout in self.plan.keepouts:
                if not apart(np.array(keepout), 1e-6) and not separated(
                        quad, _box_quad(keepout), 1e-6):
                    return False
        for other in self.placed:
            if other.z > 0.0:
                continue  # things on tables sit inside their table's footprint
            both_solid = obj.solid and other.solid
            gap = THIN_GAP if (not both_solid or other.id == partner) else SOLID_GAP
            other_quad, other_box = self._footprint(other)
            if not apart(other_box, gap) and not separated(quad, other_quad, gap):
                return False
        return True

    def add(self, obj: SceneObject, space: Space, partner: str | None = None) -> bool:
        placed = place_object(obj, len(self.objects))
        if not self.fits(placed, space, partner):
            return False
        self.objects.append(obj)
        self.placed.append(placed)
        return True

    def remove(self, object_id: str) -> None:
        """Drop an object and anything standing on it."""
        gone = {object_id} | {o.id for o in self.objects if o.placed_on == object_id}
        keep = [i for i, o in enumerate(self.objects) if o.id not in gone]
        self.objects = [self.objects[i] for i in keep]
        self.placed = [self.placed[i] for i in keep]
        for table in gone:
            if table is not None:
                self.table_slots.pop(table, None)

    def snapshot(self) -> tuple[list[SceneObject], list[PlacedObject], dict[str, list[float]]]:
        return (list(self.objects), list(self.placed),
                {k: list(v) for k, v in self.table_slots.items()})

    def restore(self, state: tuple[list[SceneObject], list[PlacedObject],
                                   dict[str, list[float]]]) -> None:
        self.objects, self.placed, self.table_slots = state

    # ------------------------------------------------------------ poses
    def _wall_pose(self, space: Space, depth_offset: float, width: float,
                   exterior: bool = False) -> tuple[float, float, float] | None:
        """A pose against a random wall of the space, clear of its doorways (and, with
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
        for gap in self.plan.gaps:
            if (gap.axis == axis and abs(gap.line - line) < 1e-6
                    and gap.a - 0.15 < along + width / 2 and along - width / 2 < gap.b + 0.15):
                return None  # would stand in (or hang over) a doorway
        face = {"north": y1, "south": y0, "east": x1, "west": x0}[side]
        inward = {"north": -1.0, "south": 1.0, "east": -1.0, "west": 1.0}[side]
        if exterior:
            # an outside wall has nothing behind it, along all of the object's width
            ends = (along - width / 2, along, along + width / 2)
            probes = [(a, line - inward * 0.3) if axis == "y" else (line - inward * 0.3, a)
                      for a in ends]
            if not all(self.plan.outside(*p) for p in probes):
                return None
        offset = face + inward * depth_offset
        if side in ("north", "south"):
            return tidy(along), tidy(offset), INWARD[side]
        return tidy(offset), tidy(along), INWARD[side]

    def place(self, category: str, space: Space, name: str | None = None,
              exterior: bool = False) -> bool:
        """Try to place one object of a kind (with its companions) in a space."""
        if mounting(category) == "table_top":
            return self._on_a_table(category, space)
        return any(self._try(category, space, name, exterior) for _ in range(MAX_TRIES))

    def _try(self, category: str, space: Space, name: str | None, exterior: bool) -> bool:
        rng = self.rng
        kind = CATEGORIES[category]
        w, d, _ = kind.size
        x0, y0, x1, y1 = space.interior
        how = mounting(category)
        if how == "wall":
            pose = self._wall_pose(space, 0.0, w, exterior=exterior)
            if pose is None:
                return False
            x, y, heading = pose
        elif how == "backed" or (how == "corner" and rng.random() < 0.3):
            pose = self._wall_pose(space, d / 2 + 0.03, w)
            if pose is None:
                return False
            x, y, heading = pose
        elif how == "corner":
            cx = x0 + w / 2 + 0.1 if rng.random() < 0.5 else x1 - w / 2 - 0.1
            cy = y0 + d / 2 + 0.1 if rng.random() < 0.5 else y1 - d / 2 - 0.1
            x, y, heading = tidy(cx), tidy(cy), float(rng.integers(0, 360))
        else:
            reach = math.hypot(w, d) / 2 + 0.05
            if x1 - x0 < 2 * reach or y1 - y0 < 2 * reach:
                return False
            x = tidy(float(rng.uniform(x0 + reach, x1 - reach)))
            y = tidy(float(rng.uniform(y0 + reach, y1 - reach)))
            if category in ("table", "chair_row"):
                heading = float(rng.choice([0.0, 90.0, 180.0, 270.0]))
            elif category == "box":
                heading = float(rng.choice([0.0, 90.0]) + rng.uniform(-20, 20))
            else:
                heading = float(rng.integers(0, 360))
            heading = tidy(heading, 1.0)
        obj = SceneObject(id=self.new_id(category), category=category,
                          colour=self.colour(category), name=name, x=x, y=y, heading=heading,
                          label=self.sign_text(category))
        if not self.add(obj, space):
            return False
        if category == "table":
            self.table_slots[str(obj.id)] = [-0.3, 0.3]
            self._chairs(obj, space)
            if rng.random() < 0.4 and "flowerpot" in CATEGORIES:
                self._on_a_table("flowerpot", space)  # the paper's "table with a flowerpot"
        return True

    def sign_text(self, category: str) -> str | None:
        """What a sign says: the way to one of the building's rooms, or a warning."""
        if category == "wet_floor_sign":
            return "Wet floor"  # short: the sign draws its label in capitals
        if category not in ("sign", "wall_sign"):
            return None
        texts = [SIGN_TEXT.get(r.kind, r.kind.capitalize()) for r in self.plan.rooms]
        texts += ["Fire exit", "Exit"]
        return texts[int(self.rng.integers(len(texts)))]

    def _tables_in(self, space: Space) -> list[SceneObject]:
        x0, y0, x1, y1 = space.interior
        return [o for o in self.objects if o.category == "table" and o.id is not None
                and self.table_slots.get(o.id) and x0 <= o.x <= x1 and y0 <= o.y <= y1]

    def _on_a_table(self, category: str, space: Space) -> bool:
        """Something that stands on a table: on a free half of one in the space (a new
        table when none has room)."""
        width, depth, _ = CATEGORIES[category].size
        table_size = CATEGORIES["table"].size
        if width > table_size[0] / 2 + 0.05 or depth > table_size[1]:
            return False
        tables = self._tables_in(space)
        if not tables and not self.place("table", space):
            return False
        table = (tables or self._tables_in(space))[0]
        assert table.id is not None  # every object placed here has an id
        slots = self.table_slots[table.id]
        right = slots.pop(int(self.rng.integers(len(slots))))
        rad = math.radians(table.heading)
        fx, fy = math.sin(rad), math.cos(rad)  # the table's front; its right is (fy, -fx)
        front = float(self.rng.uniform(-0.05, 0.05))
        # screens and ovens face the table's front, where its chairs are
        obj = SceneObject(id=self.new_id(category), category=category,
                          colour=self.colour(category),
                          x=tidy(table.x + right * fy + front * fx),
                          y=tidy(table.y - right * fx + front * fy),
                          heading=tidy(table.heading % 360.0, 1.0), placed_on=table.id)
        self.objects.append(obj)
        self.placed.append(place_object(obj, len(self.objects), elevation=table_size[2]))
        return True

    def _chairs(self, table: SceneObject, space: Space) -> None:
        rng = self.rng
        kind = CATEGORIES["table"]
        rad = math.radians(table.heading)
        fx, fy = math.sin(rad), math.cos(rad)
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
                                colour=self.colour("chair"), x=tidy(x), y=tidy(y),
                                heading=tidy(heading % 360.0, 1.0))
            self.add(chair, space, partner=table.id)


def wishlist(plan: Plan, rng: np.random.Generator) -> list[tuple[str, Space]]:
    """What to try to place, and where: each room's characteristic kinds first, then some of
    the rest of its list, corridors their own, and a few kinds from the whole library."""
    wanted: list[tuple[str, Space]] = []
    for space in plan.rooms:
        kinds = available(AFFINITY.get(space.kind, ()))
        x0, y0, x1, y1 = space.interior
        count = int(np.clip(round((x1 - x0) * (y1 - y0) / 5.0), 2, 5))
        head, rest = kinds[:2], kinds[2:]
        picks = list(head)
        if rest:
            picks += [rest[int(i)] for i in rng.permutation(len(rest))[:max(count - 2, 0)]]
        wanted += [(kind, space) for kind in picks]
    for space in plan.corridors:
        kinds = available(AFFINITY["corridor"])
        x0, y0, x1, y1 = space.interior
        count = max(2, round(max(x1 - x0, y1 - y0) / 3.5))
        wanted += [(kinds[int(i)], space) for i in rng.permutation(len(kinds))[:count]]
    # a few kinds from the whole library, each where it belongs (a kind no room type lists
    # can stand anywhere), so that every kind turns up across buildings
    everything = furniture_kinds()
    listed = {kind for kinds in AFFINITY.values() for kind in kinds}
    for _ in range(2):
        kind = everything[int(rng.integers(len(everything)))]
        homes = [s for s in plan.spaces if kind in AFFINITY.get(s.kind, ())]
        if kind not in listed:
            homes = list(plan.spaces)
        if homes:
            wanted.append((kind, homes[int(rng.integers(len(homes)))]))
    return wanted
