"""Which kinds and colours a vision model mistakes for which: the hallucination model's data.

Hand-made from how detectors err on indoor scenes: things of a like shape and size (a bin and
a box, a window and a door, a monitor and a television), and neighbouring colours (blue and
light blue, red and orange). A kind is never "confused" with a kind it answers to in the
ontology (a chair row is a chair): that would not be an error. Kinds missing here have no
look-alike and keep their kind.
"""

from __future__ import annotations

#: kind -> kinds it is mistaken for (ontology names, brainnav.ontology.KINDS)
SIMILAR_KINDS: dict[str, tuple[str, ...]] = {
    "chair": ("sofa", "bench", "bicycle"),
    "chair_row": ("bench", "sofa"),
    "table": ("bench", "piano", "cabinet"),
    "trash_can": ("box", "umbrella_stand", "flowerpot"),
    "plant": ("coat_rack", "lamp"),
    "flowerpot": ("trash_can", "umbrella_stand"),
    "tall_plant": ("coat_rack", "lamp"),
    "potted_tree": ("coat_rack", "lamp"),
    "cactus": ("fire_extinguisher", "lamp"),
    "cabinet": ("bookshelf", "fridge", "radiator"),
    "box": ("suitcase", "trash_can", "backpack"),
    "window": ("door", "whiteboard", "tv"),
    "door": ("elevator", "window"),
    "bookshelf": ("cabinet",),
    "backpack": ("suitcase", "box"),
    "sofa": ("bench", "bed", "chair"),
    "whiteboard": ("notice_board", "window", "tv"),
    "fire_extinguisher": ("umbrella_stand", "water_dispenser", "trash_can"),
    "printer": ("microwave", "box"),
    "copier": ("cabinet", "vending_machine"),
    "monitor": ("tv", "laptop"),
    "laptop": ("monitor",),
    "tv": ("monitor", "whiteboard"),
    "lamp": ("coat_rack",),
    "desk_lamp": ("monitor",),
    "clock": ("wall_sign",),
    "sign": ("notice_board",),
    "wall_sign": ("notice_board", "clock"),
    "wet_floor_sign": ("box",),
    "notice_board": ("whiteboard", "wall_sign"),
    "radiator": ("cabinet", "bench"),
    "elevator": ("door",),
    "water_dispenser": ("fire_extinguisher", "fridge"),
    "vending_machine": ("fridge", "copier"),
    "coat_rack": ("lamp", "tall_plant"),
    "umbrella_stand": ("trash_can",),
    "bench": ("sofa", "table"),
    "bicycle": ("chair",),
    "suitcase": ("backpack", "box"),
    "fridge": ("cabinet", "vending_machine"),
    "microwave": ("oven", "printer"),
    "oven": ("microwave", "cabinet"),
    "sink": ("toilet",),
    "toilet": ("sink",),
    "bed": ("sofa",),
    "piano": ("table", "cabinet"),
    "desk": ("bench", "piano", "cabinet"),  # as a table is
}

#: colour -> colours it is misread as (brainnav.ontology.COLOURS keys)
SIMILAR_COLOURS: dict[str, tuple[str, ...]] = {
    "white": ("light_grey", "beige"),
    "light_grey": ("white", "grey"),
    "grey": ("light_grey", "dark_grey", "metal"),
    "dark_grey": ("grey", "black"),
    "black": ("dark_grey",),
    "red": ("orange", "pink", "terracotta"),
    "orange": ("red", "yellow"),
    "yellow": ("orange", "beige"),
    "green": ("dark_green", "light_blue"),
    "dark_green": ("green", "black"),
    "blue": ("light_blue", "purple"),
    "light_blue": ("blue", "white"),
    "purple": ("blue", "pink"),
    "pink": ("red", "purple"),
    "brown": ("wood", "terracotta"),
    "wood": ("brown", "beige"),
    "beige": ("wood", "cardboard", "white"),
    "cardboard": ("beige", "brown"),
    "terracotta": ("brown", "red"),
    "skin": ("beige",),
    "metal": ("grey", "light_grey"),
    "glass": ("light_blue", "white"),
}

__all__ = ["SIMILAR_COLOURS", "SIMILAR_KINDS"]
