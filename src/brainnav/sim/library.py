"""The object library: each category is a recognisable shape built from MuJoCo primitives.

A builder gets the object's full size (width along its local x = right, depth along local y =
front, height) and its main colour, and returns primitives in the object's local frame (z from
the floor up). Shapes are made to be told apart by a person, and so by a vision model: a chair
has legs, a seat and a back; a trash can is an open cylinder; a door has a frame and a handle.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

RGBA = tuple[float, float, float, float]

COLOURS: dict[str, RGBA] = {
    "white": (0.93, 0.93, 0.92, 1.0),
    "light_grey": (0.72, 0.72, 0.70, 1.0),
    "grey": (0.50, 0.50, 0.52, 1.0),
    "dark_grey": (0.25, 0.25, 0.27, 1.0),
    "black": (0.08, 0.08, 0.09, 1.0),
    "red": (0.80, 0.12, 0.10, 1.0),
    "orange": (0.95, 0.50, 0.10, 1.0),
    "yellow": (0.95, 0.85, 0.15, 1.0),
    "green": (0.15, 0.60, 0.20, 1.0),
    "dark_green": (0.08, 0.38, 0.12, 1.0),
    "blue": (0.10, 0.30, 0.85, 1.0),
    "light_blue": (0.55, 0.75, 0.95, 1.0),
    "purple": (0.50, 0.20, 0.65, 1.0),
    "pink": (0.95, 0.55, 0.70, 1.0),
    "brown": (0.55, 0.35, 0.18, 1.0),
    "wood": (0.70, 0.52, 0.32, 1.0),
    "beige": (0.85, 0.78, 0.62, 1.0),
    "cardboard": (0.76, 0.60, 0.38, 1.0),
    "terracotta": (0.72, 0.36, 0.22, 1.0),
    "skin": (0.87, 0.68, 0.55, 1.0),
    "metal": (0.62, 0.64, 0.67, 1.0),
    "glass": (0.62, 0.80, 0.90, 0.55),
}


@dataclass(frozen=True, slots=True)
class Prim:
    """One MuJoCo primitive in an object's local frame (sizes follow MuJoCo's conventions)."""

    shape: str  # box (half sizes), cylinder (radius, half height), sphere (radius),
    # capsule (radius, half length), ellipsoid (three radii)
    pos: tuple[float, float, float]
    size: tuple[float, ...]
    rgba: RGBA
    euler: tuple[float, float, float] = (0.0, 0.0, 0.0)  # degrees, MuJoCo's xyz convention


Builder = Callable[[tuple[float, float, float], RGBA], list[Prim]]


@dataclass(frozen=True, slots=True)
class Category:
    """A kind of object: its default size and colour, how to draw it, whether it blocks."""

    name: str
    size: tuple[float, float, float]
    colour: str
    build: Builder
    solid: bool = True  # blocks the robot (has a collision hull)
    kind_of: tuple[str, ...] = ()  # broader categories this one also answers to
    against_wall: bool = False  # drawn flat against a wall (window, door)
    description: str = ""


def _c(name: str) -> RGBA:
    return COLOURS[name]


def _shade(rgba: RGBA, factor: float) -> RGBA:
    return (min(rgba[0] * factor, 1.0), min(rgba[1] * factor, 1.0), min(rgba[2] * factor, 1.0),
            rgba[3])


def _box(x: float, y: float, z: float, sx: float, sy: float, sz: float, rgba: RGBA,
         yaw: float = 0.0) -> Prim:
    """A box from its centre and full sizes, turned ``yaw`` degrees counter-clockwise."""
    return Prim("box", (x, y, z), (sx / 2, sy / 2, sz / 2), rgba, (0.0, 0.0, yaw))


def chair(size: tuple[float, float, float], rgba: RGBA) -> list[Prim]:
    w, d, h = size
    seat_h = h * 0.52
    leg = _c("dark_grey")
    prims = [_box(0, 0, seat_h, w, d, 0.05, rgba)]
    for sx in (-1, 1):
        for sy in (-1, 1):
            prims.append(Prim("cylinder", (sx * (w / 2 - 0.04), sy * (d / 2 - 0.04), seat_h / 2),
                              (0.018, seat_h / 2), leg))
    back_h = h - seat_h
    # the back stands at the rear (-y) edge, on two posts
    prims.append(_box(0, -d / 2 + 0.03, seat_h + back_h * 0.6, w * 0.95, 0.04, back_h * 0.7, rgba))
    for sx in (-1, 1):
        prims.append(_box(sx * (w / 2 - 0.04), -d / 2 + 0.03, seat_h + back_h * 0.3, 0.03, 0.03,
                          back_h * 0.6, leg))
    return prims


def chair_row(size: tuple[float, float, float], rgba: RGBA, count: int = 4) -> list[Prim]:
    w, d, h = size
    pitch = w / count
    prims: list[Prim] = []
    for index in range(count):
        offset = -w / 2 + pitch * (index + 0.5)
        for prim in chair((pitch * 0.8, d, h), rgba):
            prims.append(Prim(prim.shape, (prim.pos[0] + offset, prim.pos[1], prim.pos[2]),
                              prim.size, prim.rgba, prim.euler))
    return prims


def table(size: tuple[float, float, float], rgba: RGBA) -> list[Prim]:
    w, d, h = size
    prims = [_box(0, 0, h - 0.02, w, d, 0.04, rgba)]
    leg = _c("metal")
    for sx in (-1, 1):
        for sy in (-1, 1):
            prims.append(_box(sx * (w / 2 - 0.05), sy * (d / 2 - 0.05), (h - 0.04) / 2, 0.05, 0.05,
                              h - 0.04, leg))
    return prims


def trash_can(size: tuple[float, float, float], rgba: RGBA) -> list[Prim]:
    """An open cylinder: a ring of staves, a dark bottom and a rim, so the opening shows."""
    w, _, h = size
    radius = w / 2
    staves = 20
    stave_w = 2 * math.pi * radius / staves * 1.08
    prims = [Prim("cylinder", (0, 0, 0.01), (radius * 0.95, 0.01), _shade(rgba, 0.35))]
    for index in range(staves):
        angle = 2 * math.pi * index / staves
        prims.append(_box(radius * math.cos(angle), radius * math.sin(angle), h / 2, 0.015,
                          stave_w, h, rgba, yaw=math.degrees(angle)))
    # a darker rim ring at the top marks the open mouth
    for index in range(staves):
        angle = 2 * math.pi * (index + 0.5) / staves
        prims.append(_box(radius * math.cos(angle), radius * math.sin(angle), h - 0.01, 0.025,
                          stave_w, 0.02, _shade(rgba, 0.6), yaw=math.degrees(angle)))
    return prims


def plant(size: tuple[float, float, float], rgba: RGBA) -> list[Prim]:
    """A pot of green plants: a terracotta pot, soil and clustered foliage."""
    w, _, h = size
    pot_h = h * 0.3
    pot_r = w * 0.3
    prims = [
        Prim("cylinder", (0, 0, pot_h / 2), (pot_r, pot_h / 2), _c("terracotta")),
        Prim("cylinder", (0, 0, pot_h), (pot_r * 1.1, 0.02), _shade(_c("terracotta"), 0.8)),
        Prim("cylinder", (0, 0, pot_h + 0.01), (pot_r * 0.95, 0.012), _c("brown")),
        Prim("capsule", (0, 0, pot_h + (h - pot_h) * 0.3), (0.02, (h - pot_h) * 0.3),
             _c("dark_green")),
    ]
    leaves = [(0, 0, 0.75, 0.45), (0.5, 0.2, 0.5, 0.33), (-0.45, 0.25, 0.55, 0.33),
              (0.1, -0.5, 0.5, 0.33), (-0.2, -0.35, 0.85, 0.3), (0.3, 0.4, 0.88, 0.28)]
    for fx, fy, fz, fr in leaves:
        r = fr * w * 0.5
        shade = 1.0 + 0.25 * fx
        prims.append(Prim("ellipsoid", (fx * w * 0.35, fy * w * 0.35,
                                        pot_h + (h - pot_h) * fz), (r, r, r * 1.3),
                          _shade(rgba, shade)))
    return prims


def flowerpot(size: tuple[float, float, float], rgba: RGBA) -> list[Prim]:
    """A small pot with flowers, made to sit on a table."""
    w, _, h = size
    pot_h = h * 0.45
    prims = [
        Prim("cylinder", (0, 0, pot_h / 2), (w * 0.35, pot_h / 2), rgba),
        Prim("cylinder", (0, 0, pot_h + 0.005), (w * 0.32, 0.008), _c("brown")),
    ]
    for index, colour in enumerate(("red", "yellow", "pink", "orange", "purple")):
        angle = 2 * math.pi * index / 5
        fx, fy = 0.18 * w * math.cos(angle), 0.18 * w * math.sin(angle)
        stem_h = (h - pot_h) * (0.7 + 0.06 * index)
        prims.append(Prim("capsule", (fx, fy, pot_h + stem_h / 2), (0.005, stem_h / 2),
                          _c("green")))
        prims.append(Prim("sphere", (fx, fy, pot_h + stem_h), (w * 0.12,), _c(colour)))
    prims.append(Prim("ellipsoid", (0, 0, pot_h + 0.04), (w * 0.3, w * 0.3, 0.04), _c("green")))
    return prims


def cabinet(size: tuple[float, float, float], rgba: RGBA) -> list[Prim]:
    """A cabinet: a body, two doors with a gap between them, and handles at the front (+y)."""
    w, d, h = size
    front = d / 2
    dark = _shade(rgba, 0.7)
    prims = [
        _box(0, 0, h / 2, w, d, h, rgba),
        _box(0, front + 0.003, h / 2, 0.01, 0.006, h * 0.92, dark),  # gap between the doors
        _box(0, front + 0.003, h * 0.96, w * 0.98, 0.006, 0.015, dark),
        _box(0, front + 0.003, 0.06, w, 0.008, 0.1, _c("dark_grey")),  # plinth
    ]
    for sx in (-1, 1):
        prims.append(_box(sx * 0.05, front + 0.02, h * 0.55, 0.02, 0.03, 0.16, _c("metal")))
    return prims


def box(size: tuple[float, float, float], rgba: RGBA) -> list[Prim]:
    """A cardboard box with a tape stripe over its top."""
    w, d, h = size
    return [
        _box(0, 0, h / 2, w, d, h, rgba),
        _box(0, 0, h + 0.002, 0.06, d * 1.001, 0.004, _c("beige")),
        _box(0, d / 2 + 0.002, h - 0.06, 0.06, 0.004, 0.12, _c("beige")),
        _box(0, -d / 2 - 0.002, h - 0.06, 0.06, 0.004, 0.12, _c("beige")),
    ]


def window(size: tuple[float, float, float], rgba: RGBA) -> list[Prim]:
    """A window on a wall: frame, sill, four glass panes, facing +y (into the room)."""
    w, d, h = size
    sill_z = 0.8
    glass_h = h - sill_z
    frame = rgba
    prims = [
        _box(0, 0.01, sill_z + glass_h / 2, w, 0.01, glass_h, _c("glass")),
        _box(0, 0.05, sill_z - 0.02, w + 0.1, 0.1, 0.04, _c("white")),  # sill
    ]
    for z in (sill_z, sill_z + glass_h / 2, h):
        prims.append(_box(0, 0.025, z, w + 0.06, 0.04, 0.06, frame))
    for x in (-w / 2, 0.0, w / 2):
        prims.append(_box(x, 0.025, sill_z + glass_h / 2, 0.06, 0.04, glass_h, frame))
    return prims


def door(size: tuple[float, float, float], rgba: RGBA) -> list[Prim]:
    """A closed door on a wall: frame, leaf, handle and a small window, facing +y."""
    w, d, h = size
    frame = _c("white")
    prims = [
        _box(0, 0.02, h / 2, w - 0.1, 0.04, h - 0.05, rgba),  # leaf
        _box(-w / 2 + 0.03, 0.03, h / 2, 0.06, 0.06, h, frame),
        _box(w / 2 - 0.03, 0.03, h / 2, 0.06, 0.06, h, frame),
        _box(0, 0.03, h - 0.03, w, 0.06, 0.06, frame),
        _box(0, 0.045, h * 0.72, w * 0.35, 0.01, h * 0.2, _c("glass")),
        # lever handle and its plate
        _box(w / 2 - 0.15, 0.05, h * 0.47, 0.04, 0.01, 0.14, _c("metal")),
        Prim("capsule", (w / 2 - 0.2, 0.08, h * 0.5), (0.012, 0.06), _c("metal"), (0, 90, 0)),
    ]
    return prims


def staircase(size: tuple[float, float, float], rgba: RGBA) -> list[Prim]:
    """Stairs rising away from the front (+y faces the bottom step), with a railing."""
    w, d, h = size
    steps = 8
    run = d / steps
    rise = h / steps
    prims: list[Prim] = []
    for index in range(steps):
        top = rise * (index + 1)
        y = d / 2 - run * (index + 0.5)
        prims.append(_box(0, y, top / 2, w, run, top, rgba if index % 2 else _shade(rgba, 0.85)))
        prims.append(_box(0, y + run / 2 - 0.015, top + 0.005, w, 0.03, 0.01, _c("dark_grey")))
    for sx in (-1, 1):
        for index in range(0, steps, 2):
            y = d / 2 - run * (index + 0.5)
            top = rise * (index + 1)
            prims.append(_box(sx * (w / 2 - 0.03), y, top + 0.45, 0.03, 0.03, 0.9, _c("metal")))
        # the hand rail rises towards -y: tilt a z capsule about x by atan2(d, h)
        tilt = math.degrees(math.atan2(d, h))
        prims.append(Prim("capsule", (sx * (w / 2 - 0.03), 0, h / 2 + 0.9),
                          (0.025, (d * d + h * h) ** 0.5 / 2), _c("metal"), (tilt, 0, 0)))
    return prims


def person(size: tuple[float, float, float], rgba: RGBA,
           trousers: RGBA | None = None) -> list[Prim]:
    """A standing person facing +y: legs in trousers, a shirt, arms, head and hair."""
    w, d, h = size
    legs = trousers or _c("blue")
    leg_h = h * 0.47
    torso_h = h * 0.33
    head_r = h * 0.065
    prims: list[Prim] = []
    for sx in (-1, 1):
        prims.append(Prim("capsule", (sx * w * 0.17, 0, leg_h / 2), (w * 0.11, leg_h / 2 - 0.05),
                          legs))
        prims.append(_box(sx * w * 0.17, 0.04, 0.03, w * 0.2, d * 0.55, 0.06, _c("black")))
        prims.append(Prim("capsule", (sx * w * 0.46, 0, leg_h + torso_h * 0.55),
                          (w * 0.08, torso_h * 0.42), rgba))
        prims.append(Prim("sphere", (sx * w * 0.46, 0, leg_h + torso_h * 0.05), (w * 0.08,),
                          _c("skin")))
    prims.append(Prim("ellipsoid", (0, 0, leg_h + torso_h / 2), (w * 0.36, d * 0.4, torso_h / 2),
                      rgba))
    prims.append(Prim("cylinder", (0, 0, leg_h + torso_h + 0.03), (0.05, 0.04), _c("skin")))
    head_z = h - head_r
    prims.append(Prim("sphere", (0, 0, head_z), (head_r,), _c("skin")))
    prims.append(Prim("ellipsoid", (0, -head_r * 0.2, head_z + head_r * 0.35),
                      (head_r * 1.05, head_r * 1.05, head_r * 0.7), _c("black")))
    for sx in (-1, 1):
        prims.append(Prim("sphere", (sx * head_r * 0.35, head_r * 0.9, head_z + head_r * 0.1),
                          (head_r * 0.12,), _c("black")))
    return prims


def intersection(size: tuple[float, float, float], rgba: RGBA) -> list[Prim]:
    """Floor tape marking a crossing: a cross and a square border, flat on the floor."""
    w, d, _ = size
    tape = 0.06
    return [
        _box(0, 0, 0.002, w, tape, 0.004, rgba),
        _box(0, 0, 0.002, tape, d, 0.004, rgba),
        _box(0, d / 2, 0.002, w, tape, 0.004, rgba),
        _box(0, -d / 2, 0.002, w, tape, 0.004, rgba),
        _box(w / 2, 0, 0.002, tape, d, 0.004, rgba),
        _box(-w / 2, 0, 0.002, tape, d, 0.004, rgba),
    ]


def bookshelf(size: tuple[float, float, float], rgba: RGBA) -> list[Prim]:
    w, d, h = size
    prims = [
        _box(0, -d / 2 + 0.01, h / 2, w, 0.02, h, rgba),
        _box(-w / 2 + 0.01, 0, h / 2, 0.02, d, h, rgba),
        _box(w / 2 - 0.01, 0, h / 2, 0.02, d, h, rgba),
    ]
    shelves = 5
    book_colours = ("red", "blue", "green", "yellow", "white", "purple", "orange")
    for index in range(shelves + 1):
        z = h * index / shelves
        prims.append(_box(0, 0, max(z, 0.01), w, d, 0.02, rgba))
        if index < shelves:
            for book in range(6):
                bx = -w / 2 + 0.08 + book * (w - 0.16) / 6
                bh = h / shelves * (0.6 + 0.05 * (book % 3))
                prims.append(_box(bx, 0.01, z + bh / 2 + 0.01, 0.05, d * 0.8, bh,
                                  _c(book_colours[(book + index) % len(book_colours)])))
    return prims


def backpack(size: tuple[float, float, float], rgba: RGBA) -> list[Prim]:
    w, d, h = size
    return [
        Prim("ellipsoid", (0, 0, h / 2), (w / 2, d / 2, h / 2), rgba),
        Prim("ellipsoid", (0, d * 0.35, h * 0.35), (w * 0.38, d * 0.25, h * 0.22),
             _shade(rgba, 0.85)),
        _box(0, -d * 0.45, h * 0.55, w * 0.5, 0.02, h * 0.6, _c("black")),
    ]


def sofa(size: tuple[float, float, float], rgba: RGBA) -> list[Prim]:
    w, d, h = size
    seat_h = h * 0.5
    return [
        _box(0, 0.05, seat_h / 2, w, d - 0.1, seat_h, rgba),
        _box(0, -d / 2 + 0.1, h / 2, w, 0.2, h, _shade(rgba, 0.9)),
        _box(-w / 2 + 0.08, 0, seat_h * 1.25, 0.16, d, seat_h * 0.5, _shade(rgba, 0.9)),
        _box(w / 2 - 0.08, 0, seat_h * 1.25, 0.16, d, seat_h * 0.5, _shade(rgba, 0.9)),
    ]


def whiteboard(size: tuple[float, float, float], rgba: RGBA) -> list[Prim]:
    w, d, h = size
    return [
        _box(0, 0.015, h - 0.6, w, 0.02, 1.0, _c("white")),
        _box(0, 0.03, h - 1.12, w, 0.06, 0.04, _c("metal")),
        _box(0, 0.02, h - 0.6, w + 0.04, 0.01, 1.04, rgba),
    ]


def _row_builder(size: tuple[float, float, float], rgba: RGBA) -> list[Prim]:
    return chair_row(size, rgba)


def _person_builder(size: tuple[float, float, float], rgba: RGBA) -> list[Prim]:
    return person(size, rgba)


CATEGORIES: dict[str, Category] = {
    c.name: c
    for c in (
        Category("chair", (0.45, 0.45, 0.9), "blue", chair, description="a chair"),
        Category("chair_row", (2.0, 0.5, 0.9), "grey", _row_builder, kind_of=("chair",),
                 description="a row of chairs"),
        Category("table", (1.2, 0.7, 0.75), "wood", table, description="a table"),
        Category("trash_can", (0.36, 0.36, 0.6), "blue", trash_can, kind_of=("bin",),
                 description="a trash can"),
        Category("plant", (0.5, 0.5, 1.0), "green", plant, description="a pot of green plants"),
        Category("flowerpot", (0.18, 0.18, 0.3), "terracotta", flowerpot, solid=False,
                 kind_of=("plant",), description="a flowerpot"),
        Category("cabinet", (0.9, 0.45, 1.8), "grey", cabinet, description="a cabinet"),
        Category("box", (0.5, 0.4, 0.4), "cardboard", box, description="a cardboard box"),
        Category("window", (1.6, 0.1, 2.0), "white", window, solid=False, against_wall=True,
                 description="a window"),
        Category("door", (1.0, 0.1, 2.05), "brown", door, against_wall=True,
                 description="a door"),
        Category("staircase", (1.2, 2.4, 1.5), "grey", staircase, description="a staircase"),
        Category("person", (0.5, 0.3, 1.7), "red", _person_builder, description="a person"),
        Category("intersection", (1.2, 1.2, 0.01), "yellow", intersection, solid=False,
                 description="an intersection marked on the floor"),
        Category("bookshelf", (1.0, 0.35, 1.9), "wood", bookshelf, kind_of=("shelf",),
                 description="a bookshelf"),
        Category("backpack", (0.32, 0.2, 0.45), "white", backpack, description="a backpack"),
        Category("sofa", (1.8, 0.85, 0.85), "dark_grey", sofa, description="a sofa"),
        Category("whiteboard", (1.8, 0.1, 2.0), "grey", whiteboard, solid=False,
                 against_wall=True, description="a whiteboard"),
    )
}


def build_prims(category: str, size: tuple[float, float, float], colour: str,
                count: int = 1) -> list[Prim]:
    """The primitives of one object."""
    kind = CATEGORIES[category]
    rgba = COLOURS[colour]
    if category == "chair_row":
        return chair_row(size, rgba, count)
    return kind.build(size, rgba)


def answers_to(category: str, wanted: str) -> bool:
    """Whether an object of ``category`` counts as a ``wanted`` (a chair row is a chair)."""
    return wanted == category or wanted in CATEGORIES[category].kind_of
