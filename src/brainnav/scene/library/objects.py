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

from brainnav import ontology
from brainnav.scene.library import home as home
from brainnav.scene.library import office as office
from brainnav.scene.library.shapes import COLOURS, RGBA, Builder, Prim
from brainnav.scene.library.shapes import box as _box
from brainnav.scene.library.shapes import colour as _c
from brainnav.scene.library.shapes import euler_z_to as _euler_z_to
from brainnav.scene.library.shapes import rod as _rod
from brainnav.scene.library.shapes import shade as _shade
from brainnav.scene.library.text import sign_text


@dataclass(frozen=True, slots=True)
class Category:
    """A kind of object: its default size and colour, how to draw it, whether it blocks."""

    name: str
    size: tuple[float, float, float]
    colour: str
    build: Builder
    solid: bool = True  # blocks the robot (has a collision hull)
    against_wall: bool = False  # drawn flat against a wall (window, door)

    @property
    def kind_of(self) -> tuple[str, ...]:
        """Broader kinds this one also answers to (from the ontology)."""
        return ontology.KINDS[self.name].kind_of

    @property
    def description(self) -> str:
        return ontology.KINDS[self.name].description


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
    """An open bin: a ring of staves, a dark bottom, a thick darker rim and a foot band."""
    w, _, h = size
    radius = w / 2
    staves = 20
    stave_w = 2 * math.pi * radius / staves * 1.08
    prims = [Prim("cylinder", (0, 0, 0.01), (radius * 0.95, 0.01), _shade(rgba, 0.35))]
    for index in range(staves):
        angle = 2 * math.pi * index / staves
        prims.append(_box(radius * math.cos(angle), radius * math.sin(angle), h / 2, 0.015,
                          stave_w, h, rgba, yaw=math.degrees(angle)))
    # a thick darker rim at the top marks the open mouth, a dark band the foot
    rim = _shade(rgba, 0.55)
    for index in range(staves):
        angle = 2 * math.pi * (index + 0.5) / staves
        prims.append(_box((radius + 0.006) * math.cos(angle), (radius + 0.006) * math.sin(angle),
                          h - 0.025, 0.03, stave_w, 0.05, rim, yaw=math.degrees(angle)))
    prims.append(Prim("cylinder", (0, 0, 0.02), (radius + 0.008, 0.02), _shade(rgba, 0.45)))
    return prims


def plant(size: tuple[float, float, float], rgba: RGBA) -> list[Prim]:
    """A pot of green plants: a terracotta pot with a rim, soil, a leafy bush and long leaves."""
    w, _, h = size
    pot_h = h * 0.3
    pot_r = w * 0.3
    foliage = h - pot_h
    pot = _c("terracotta")
    prims = [
        Prim("cylinder", (0, 0, pot_h * 0.3), (pot_r * 0.82, pot_h * 0.3), _shade(pot, 0.92)),
        Prim("cylinder", (0, 0, pot_h * 0.72), (pot_r * 0.95, pot_h * 0.25), pot),
        Prim("cylinder", (0, 0, pot_h - 0.025), (pot_r * 1.1, 0.03), _shade(pot, 0.8)),
        Prim("cylinder", (0, 0, pot_h + 0.006), (pot_r * 0.98, 0.01), _c("brown")),
    ]
    leaf = rgba
    dark = _shade(rgba, 0.7)
    light = _shade(rgba, 1.25)
    # a bushy crown: a core, a low ring and a high ring of leaf clusters, a top tuft
    prims.append(Prim("ellipsoid", (0, 0, pot_h + foliage * 0.45),
                      (w * 0.3, w * 0.3, foliage * 0.32), dark))
    for index in range(6):
        angle = 2 * math.pi * index / 6
        r = w * 0.26
        prims.append(Prim("ellipsoid", (r * math.cos(angle), r * math.sin(angle),
                                        pot_h + foliage * 0.3),
                          (w * 0.2, w * 0.2, foliage * 0.17), leaf if index % 2 else light))
    for index in range(5):
        angle = 2 * math.pi * (index + 0.5) / 5
        r = w * 0.2
        prims.append(Prim("ellipsoid", (r * math.cos(angle), r * math.sin(angle),
                                        pot_h + foliage * 0.62),
                          (w * 0.17, w * 0.17, foliage * 0.16), light if index % 2 else leaf))
    prims.append(Prim("ellipsoid", (0, 0, pot_h + foliage * 0.86),
                      (w * 0.14, w * 0.14, foliage * 0.14), leaf))
    # long leaves fanning out of the crown give the silhouette its leafy edge
    for index in range(8):
        angle = 2 * math.pi * (index + 0.25) / 8
        tilt = math.radians(55 if index % 2 else 35)
        dx, dy = math.sin(tilt) * math.cos(angle), math.sin(tilt) * math.sin(angle)
        dz = math.cos(tilt)
        length = foliage * (0.3 if index % 2 else 0.36)
        base = pot_h + foliage * (0.35 if index % 2 else 0.55)
        prims.append(Prim("ellipsoid", (dx * length, dy * length, base + dz * length),
                          (w * 0.07, w * 0.025, length), dark if index % 2 else leaf,
                          _euler_z_to(dx, dy, dz)))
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
    w, _, h = size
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
    w, _, h = size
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
    """Stairs rising away from the front (+y faces the bottom step), with railings.

    Each step has a dark nosing and a yellow anti-slip strip at its edge, the sides are closed
    by darker stringers, and a rail on posts runs up each side.
    """
    w, d, h = size
    steps = 8
    run = d / steps
    rise = h / steps
    prims: list[Prim] = []
    side = _shade(rgba, 0.7)
    for index in range(steps):
        top = rise * (index + 1)
        y = d / 2 - run * (index + 0.5)
        prims.append(_box(0, y, top / 2, w - 0.06, run, top,
                          rgba if index % 2 else _shade(rgba, 0.88)))
        prims.append(_box(0, y + run / 2 - 0.02, top + 0.004, w - 0.06, 0.04, 0.008,
                          _c("yellow")))
        prims.append(_box(0, y + run / 2 + 0.002, top - 0.02, w - 0.06, 0.004, 0.04,
                          _c("dark_grey")))
        # the stringers: a darker side panel on each side of every step
        for sx in (-1, 1):
            prims.append(_box(sx * (w / 2 - 0.015), y, (top + 0.06) / 2, 0.03, run, top + 0.06,
                              side))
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
    """A standing person facing +y: shoes, trousers, a belt, a shirt with sleeves, bare
    forearms and hands, a neck, a head with hair, eyes and a nose."""
    w, d, h = size
    legs = trousers or _c("blue")
    skin = _c("skin")
    hair = (0.16, 0.11, 0.07, 1.0)
    shoe_h = h * 0.04
    leg_h = h * 0.47  # the hips
    shoulder_z = h * 0.8
    head_r = h * 0.068
    head_z = h - head_r
    leg_r = w * 0.13
    leg_x = w * 0.18
    torso_w = w * 0.72
    torso_d = d * 0.7
    arm_r = w * 0.1
    arm_x = torso_w / 2 + arm_r * 0.9
    prims: list[Prim] = []
    for sx in (-1, 1):
        prims.append(_box(sx * leg_x, d * 0.12, shoe_h / 2, w * 0.2, d * 0.85, shoe_h,
                          _c("black")))
        half = (leg_h - shoe_h) / 2
        prims.append(Prim("capsule", (sx * leg_x, 0, shoe_h + half),
                          (leg_r, max(half - leg_r * 0.6, 0.01)), legs))
        # a short sleeve, then the forearm and a hand
        elbow_z = h * 0.63
        prims.append(Prim("capsule", (sx * arm_x, 0, (shoulder_z + elbow_z) / 2),
                          (arm_r, (shoulder_z - elbow_z) / 2 - arm_r * 0.3), rgba))
        wrist_z = h * 0.5
        prims.append(Prim("capsule", (sx * arm_x, d * 0.05, (elbow_z + wrist_z) / 2),
                          (arm_r * 0.8, (elbow_z - wrist_z) / 2), skin))
        prims.append(Prim("sphere", (sx * arm_x, d * 0.05, wrist_z - arm_r * 0.6),
                          (arm_r * 0.95,), skin))
    prims.append(_box(0, 0, leg_h - h * 0.02, torso_w * 0.95, torso_d * 0.95, h * 0.09, legs))
    prims.append(_box(0, 0, leg_h + h * 0.025, torso_w * 0.97, torso_d * 0.97, h * 0.025,
                      _c("black")))
    torso_bottom = leg_h + h * 0.035
    torso_top = shoulder_z
    prims.append(_box(0, 0, (torso_bottom + torso_top) / 2, torso_w, torso_d,
                      torso_top - torso_bottom, rgba))
    # rounded shoulders and a collar
    prims.append(Prim("capsule", (0, 0, shoulder_z), (torso_d * 0.5, torso_w / 2 - torso_d * 0.3),
                      rgba, (0, 90, 0)))
    neck_z = shoulder_z + (head_z - head_r - shoulder_z) / 2 + 0.01
    prims.append(Prim("cylinder", (0, 0, neck_z), (w * 0.09, (head_z - head_r - shoulder_z) / 2
                                                   + 0.03), skin))
    prims.append(Prim("ellipsoid", (0, 0, head_z), (head_r * 0.9, head_r, head_r * 1.05), skin))
    prims.append(Prim("ellipsoid", (0, -head_r * 0.15, head_z + head_r * 0.3),
                      (head_r * 0.97, head_r * 0.95, head_r * 0.85), hair))
    for sx in (-1, 1):
        prims.append(Prim("sphere", (sx * head_r * 0.35, head_r * 0.9, head_z + head_r * 0.05),
                          (head_r * 0.12,), _c("black")))
        prims.append(Prim("sphere", (sx * head_r * 0.9, 0, head_z), (head_r * 0.2,), skin))
    prims.append(Prim("sphere", (0, head_r * 1.0, head_z - head_r * 0.2), (head_r * 0.14,),
                      _shade(skin, 0.9)))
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
    """A backpack standing upright: a body with rounded top corners, a front pocket with a zip,
    shoulder straps at the back (-y) and a carry loop on top."""
    w, d, h = size
    r = w * 0.3
    body_d = d * 0.8
    dark = _shade(rgba, 0.72)
    strap = _c("black")
    prims = [
        _box(0, 0, (h - r) / 2, w, body_d, h - r, rgba),
        _box(0, 0, h - r / 2, w - 2 * r, body_d, r, rgba),
        _box(0, body_d / 2 + d * 0.08, h * 0.28, w * 0.74, d * 0.16, h * 0.4, dark),  # pocket
        _box(0, body_d / 2 + d * 0.165, h * 0.42, w * 0.6, 0.006, 0.014, strap),  # its zip
        Prim("capsule", (0, -d * 0.1, h + 0.005), (0.014, w * 0.12), strap, (0, 90, 0)),
        _box(0, 0, 0.015, w * 1.02, body_d * 1.02, 0.03, strap),  # the base
    ]
    for sx in (-1, 1):
        prims.append(Prim("cylinder", (sx * (w / 2 - r), 0, h - r), (r, body_d / 2), rgba,
                          (90, 0, 0)))
        prims.append(Prim("capsule", (sx * w * 0.22, -body_d / 2 - 0.02, h * 0.5),
                          (0.022, h * 0.3), strap))
        # webbing straps down the front, over the pocket
        prims.append(_box(sx * w * 0.2, body_d / 2 + d * 0.17, h * 0.5, 0.025, 0.008, h * 0.62,
                          strap))
    return prims


def sofa(size: tuple[float, float, float], rgba: RGBA) -> list[Prim]:
    """A sofa facing +y: short legs, a base, seat and back cushions, rounded arms."""
    w, d, h = size
    leg_h = 0.08
    seat_h = h * 0.5
    arm_w = min(0.2, w * 0.12)
    arm_h = h * 0.72
    back_d = min(0.22, d * 0.26)
    frame = _shade(rgba, 0.8)
    cushion = rgba
    seats = 3 if w >= 1.5 else 2
    inner = w - 2 * arm_w
    pitch = inner / seats
    prims = [_box(0, 0, leg_h + (seat_h - 0.14 - leg_h) / 2, w, d, seat_h - 0.14 - leg_h, frame),
             _box(0, -d / 2 + back_d / 2, leg_h + (h - leg_h) / 2, w, back_d, h - leg_h, frame)]
    for sx in (-1, 1):
        for sy in (-1, 1):
            prims.append(Prim("cylinder", (sx * (w / 2 - 0.06), sy * (d / 2 - 0.06), leg_h / 2),
                              (0.025, leg_h / 2), _c("black")))
        prims.append(_box(sx * (w / 2 - arm_w / 2), 0, leg_h + (arm_h - leg_h) / 2, arm_w, d,
                          arm_h - leg_h, frame))
        prims.append(Prim("capsule", (sx * (w / 2 - arm_w / 2), 0, arm_h), (arm_w / 2, d / 2 -
                                                                           arm_w / 2), frame,
                          (90, 0, 0)))
    seat_depth = d - back_d - 0.02
    for index in range(seats):
        x = -inner / 2 + pitch * (index + 0.5)
        prims.append(_box(x, d / 2 - seat_depth / 2, seat_h - 0.07, pitch - 0.03, seat_depth,
                          0.14, cushion))
        prims.append(_box(x, -d / 2 + back_d + 0.07, seat_h + (h - 0.05 - seat_h) / 2,
                          pitch - 0.03, 0.14, h - 0.05 - seat_h, cushion))
    return prims


def whiteboard(size: tuple[float, float, float], rgba: RGBA) -> list[Prim]:
    """A whiteboard on a wall, facing +y: a white surface in a frame of the main colour, a pen
    tray with markers, and some writing on it."""
    w, _, h = size
    board_h = min(1.0, h * 0.55)
    zc = h - 0.2 - board_h / 2
    bottom = zc - board_h / 2
    surface = (0.99, 0.99, 0.99, 1.0)
    frame = rgba
    prims = [
        _box(0, 0.012, zc, w, 0.02, board_h, surface),
        _box(0, 0.02, zc + board_h / 2 + 0.02, w + 0.08, 0.04, 0.04, frame),
        _box(0, 0.02, bottom - 0.02, w + 0.08, 0.04, 0.04, frame),
        _box(-w / 2 - 0.02, 0.02, zc, 0.04, 0.04, board_h + 0.08, frame),
        _box(w / 2 + 0.02, 0.02, zc, 0.04, 0.04, board_h + 0.08, frame),
        _box(0, 0.05, bottom - 0.05, w * 0.8, 0.07, 0.02, frame),  # pen tray
    ]
    for index, colour in enumerate(("red", "blue", "black")):
        prims.append(Prim("capsule", (-w * 0.2 + index * 0.12, 0.06, bottom - 0.03),
                          (0.01, 0.05), _c(colour), (0, 90, 0)))
    # writing: lines of "text", an underlined title and a boxed diagram
    ink = _c("blue")
    prims.append(_box(-w * 0.22, 0.024, zc + board_h * 0.34, w * 0.36, 0.004, 0.03, ink))
    prims.append(_box(-w * 0.22, 0.024, zc + board_h * 0.27, w * 0.4, 0.004, 0.008, _c("red")))
    for row in range(3):
        prims.append(_box(-w * 0.25 + 0.02 * row, 0.024, zc + board_h * (0.12 - 0.14 * row),
                          w * (0.36 - 0.05 * row), 0.004, 0.02, _c("dark_grey")))
    prims.append(_box(w * 0.25, 0.024, zc + board_h * 0.2, w * 0.22, 0.004, 0.012, ink))
    prims.append(_box(w * 0.25, 0.024, zc - board_h * 0.2, w * 0.22, 0.004, 0.012, ink))
    prims.append(_box(w * 0.14, 0.024, zc, 0.012, 0.004, board_h * 0.4, ink))
    prims.append(_box(w * 0.36, 0.024, zc, 0.012, 0.004, board_h * 0.4, ink))
    return prims


def fire_extinguisher(size: tuple[float, float, float], rgba: RGBA) -> list[Prim]:
    """A fire extinguisher standing against a wall (local y from the wall at 0 to the front):
    a red cylinder with a domed top and a black foot, a white label, a metal valve with a black
    carrying handle and squeeze lever, a pressure gauge, and a black hose down to its nozzle."""
    w, d, h = size
    r = min(w, d) * 0.4
    cy = d / 2
    body_h = h * 0.76
    dark = _c("black")
    prims = [
        Prim("cylinder", (0, cy, body_h / 2), (r, body_h / 2), rgba),
        Prim("ellipsoid", (0, cy, body_h), (r, r, h * 0.08), rgba),
        Prim("cylinder", (0, cy, 0.015), (r * 1.03, 0.015), dark),  # the foot ring
        _box(0, cy + r * 0.93, body_h * 0.5, r * 1.1, r * 0.16, body_h * 0.3, _c("white")),
        _box(0, cy + r * 1.0, body_h * 0.52, r * 0.8, 0.004, body_h * 0.05, rgba),  # label text
        Prim("cylinder", (0, cy, h * 0.88), (r * 0.3, h * 0.05), _c("metal")),  # valve neck
        _box(0, cy + r * 0.25, h * 0.955, r * 0.35, r * 1.5, h * 0.025, dark, yaw=0.0),
        _box(0, cy + r * 0.3, h * 0.91, r * 0.35, r * 1.3, h * 0.02, dark),  # squeeze lever
        Prim("cylinder", (r * 0.45, cy + r * 0.3, h * 0.88), (r * 0.22, 0.008), _c("white"),
             (0, 90, 0)),  # gauge
    ]
    # the hose leaves the valve at the front, runs down the front-right of the body and ends
    # in a nozzle clipped near the foot
    top = (r * 0.3, cy + r * 0.8, h * 0.86)
    bottom = (r * 0.95, cy + r * 0.7, h * 0.3)
    prims.append(_rod(top, bottom, 0.011, dark))
    prims.append(Prim("cylinder", (bottom[0], bottom[1], bottom[2] - 0.04), (0.016, 0.04), dark))
    return prims


def _row_builder(size: tuple[float, float, float], rgba: RGBA) -> list[Prim]:
    return chair_row(size, rgba)


def _person_builder(size: tuple[float, float, float], rgba: RGBA) -> list[Prim]:
    return person(size, rgba)


CATEGORIES: dict[str, Category] = {
    c.name: c
    for c in (
        Category("chair", (0.45, 0.45, 0.9), "blue", chair),
        Category("chair_row", (2.0, 0.5, 0.9), "grey", _row_builder),
        Category("table", (1.2, 0.7, 0.75), "wood", table),
        Category("trash_can", (0.36, 0.36, 0.6), "blue", trash_can),
        Category("plant", (0.5, 0.5, 1.0), "green", plant),
        Category("flowerpot", (0.18, 0.18, 0.3), "terracotta", flowerpot, solid=False),
        Category("cabinet", (0.9, 0.45, 1.8), "grey", cabinet),
        Category("box", (0.5, 0.4, 0.4), "cardboard", box),
        Category("window", (1.6, 0.1, 2.0), "white", window, solid=False, against_wall=True),
        Category("door", (1.0, 0.1, 2.05), "brown", door, against_wall=True),
        Category("staircase", (1.2, 2.4, 1.5), "grey", staircase),
        Category("person", (0.5, 0.3, 1.7), "red", _person_builder),
        Category("intersection", (1.2, 1.2, 0.01), "yellow", intersection, solid=False),
        Category("bookshelf", (1.0, 0.35, 1.9), "wood", bookshelf),
        Category("backpack", (0.32, 0.2, 0.45), "white", backpack),
        Category("sofa", (1.8, 0.85, 0.85), "dark_grey", sofa),
        Category("whiteboard", (1.8, 0.1, 2.0), "grey", whiteboard, solid=False,
                 against_wall=True),
        Category("fire_extinguisher", (0.18, 0.18, 0.55), "red", fire_extinguisher,
                 against_wall=True),
        # office, lab and corridor
        Category("printer", (0.5, 0.42, 0.32), "light_grey", office.printer),
        Category("copier", (0.75, 0.6, 1.15), "light_grey", office.copier),
        Category("monitor", (0.56, 0.2, 0.45), "black", office.monitor, solid=False),
        Category("laptop", (0.34, 0.3, 0.24), "dark_grey", office.laptop, solid=False),
        Category("tv", (1.2, 0.45, 1.25), "black", office.tv),
        Category("lamp", (0.45, 0.45, 1.6), "beige", office.lamp),
        Category("desk_lamp", (0.18, 0.3, 0.45), "black", office.desk_lamp, solid=False),
        Category("clock", (0.4, 0.06, 2.1), "black", office.clock, solid=False,
                 against_wall=True),
        Category("sign", (0.6, 0.3, 1.5), "blue", office.sign),
        Category("wall_sign", (0.45, 0.04, 2.2), "green", office.wall_sign, solid=False,
                 against_wall=True),
        Category("wet_floor_sign", (0.3, 0.35, 0.62), "yellow", office.wet_floor_sign),
        Category("notice_board", (1.2, 0.05, 1.9), "cardboard", office.notice_board,
                 solid=False, against_wall=True),
        Category("radiator", (1.0, 0.1, 0.7), "white", office.radiator, against_wall=True),
        Category("elevator", (1.6, 0.08, 2.2), "metal", office.elevator, against_wall=True),
        Category("water_dispenser", (0.32, 0.32, 1.35), "white", office.water_dispenser),
        Category("vending_machine", (0.9, 0.8, 1.85), "red", office.vending_machine),
        Category("coat_rack", (0.55, 0.55, 1.8), "wood", office.coat_rack),
        Category("umbrella_stand", (0.3, 0.3, 0.85), "black", office.umbrella_stand),
        Category("bench", (1.5, 0.5, 0.8), "wood", office.bench),
        Category("bicycle", (1.7, 0.5, 1.0), "blue", office.bicycle),
        Category("suitcase", (0.42, 0.26, 0.68), "dark_grey", office.suitcase),
        # plants, kitchen, washroom, home
        Category("cactus", (0.35, 0.35, 0.95), "green", home.cactus),
        Category("tall_plant", (0.7, 0.7, 1.6), "green", home.tall_plant),
        Category("potted_tree", (0.8, 0.8, 2.0), "green", home.potted_tree),
        Category("fridge", (0.7, 0.7, 1.8), "white", home.fridge),
        Category("microwave", (0.5, 0.38, 0.3), "white", home.microwave),
        Category("oven", (0.6, 0.6, 0.9), "white", home.oven),
        Category("sink", (0.6, 0.5, 1.75), "wood", home.sink, against_wall=True),
        Category("toilet", (0.4, 0.7, 0.8), "white", home.toilet, against_wall=True),
        Category("bed", (1.4, 2.0, 1.1), "blue", home.bed),
        Category("piano", (1.5, 0.6, 1.25), "black", home.piano),
        # drawn as a table is: the paper's lab drew its desks so before they were desks
        Category("desk", (1.4, 0.7, 0.75), "wood", table),
    )
}


#: Kinds that carry lettering: what their scene label says they read (see library_text).
LETTERED: dict[str, Callable[[tuple[float, float, float], RGBA, str | None], list[Prim]]] = {
    "sign": office.sign,
    "wall_sign": office.wall_sign,
}


def build_prims(category: str, size: tuple[float, float, float], colour: str,
                count: int = 1, label: str | None = None) -> list[Prim]:
    """The primitives of one object; a sign's ``label`` puts its words on the sign."""
    kind = CATEGORIES[category]
    rgba = COLOURS[colour]
    if category in LETTERED:
        return LETTERED[category](size, rgba, sign_text(label))
    if category == "chair_row":
        # a row of one would be drawn as a bench: without a count, seat one chair per 0.5 m
        if count <= 1:
            count = max(2, round(size[0] / 0.5))
        return chair_row(size, rgba, count)
    return kind.build(size, rgba)


answers_to = ontology.answers_to

# the library draws exactly the ontology's kinds, in every one of its colours
assert tuple(CATEGORIES) == ontology.CATEGORY_NAMES, "sim library and ontology disagree"
assert set(COLOURS) == set(ontology.COLOURS), "sim colours and ontology colours disagree"
