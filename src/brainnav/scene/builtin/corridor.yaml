# The hallway of the paper's corridor experiments: a 2 m wide hallway running north (+y) from
# the start, an office on the left and a storage room on the right (both with open doorways),
# the laboratory's closed main door further along on the right, and a staircase at the end.
# Along the hallway, in order: the blue trash bin, a pot of green plants, the staircase.
name: corridor
description: "A 2 m hallway with an office and a storage room off it, the laboratory's main door on the right and a staircase at the end"
wall_height: 2.6
floor_colour: beige
start: {x: 0.0, y: 0.0, heading: 0}
rooms:
  # west of the hallway: an office, doorway in its east wall (y -0.9..0.1)
  - name: office
    x: -4.2
    y: -1.5
    width: 3.2
    depth: 4.1
    wall_colour: light_blue
    doors:
      - {side: east, offset: 1.1, width: 1.0}
  # east of the hallway: a storage room, doorway in its west wall (y 0.0..1.0)
  - name: storage room
    x: 1.0
    y: -1.5
    width: 3.2
    depth: 3.7
    wall_colour: light_blue
    doors:
      - {side: west, offset: 2.0, width: 1.0}
  # the laboratory, north of the storage room (which gives it its south wall); its main door
  # is a closed door drawn on the hallway side of its west wall
  - name: laboratory
    x: 1.0
    y: 2.2
    width: 3.2
    depth: 3.8
    wall_colour: light_blue
    open_sides: [south]
walls:
  - {start: [-1.0, 2.6], end: [-1.0, 6.0], colour: light_blue}  # hallway, west side
  - {start: [-1.0, -1.5], end: [1.0, -1.5], colour: light_blue}  # hallway, south end
  - {start: [-1.0, 6.0], end: [1.0, 6.0], colour: light_blue}  # hallway, north end
areas:
  - {name: hallway, category: corridor, x: -1.0, y: -1.5, width: 2.0, depth: 7.5}
  - {name: office, category: room, x: -4.2, y: -1.5, width: 3.2, depth: 4.1}
  - {name: storage room, category: room, x: 1.0, y: -1.5, width: 3.2, depth: 3.7}
  - {name: laboratory, category: room, x: 1.0, y: 2.2, width: 3.2, depth: 3.8}
objects:
  # --- the hallway, from the start northwards
  - {id: trash-bin, category: trash_can, colour: blue, x: -0.72, y: 1.6}
  - {id: plant, category: plant, colour: green, x: -0.67, y: 3.0}
  - {id: lab-main-door, category: door, colour: brown, name: laboratory main door, x: 0.95,
     y: 3.6, heading: 270}
  - {id: staircase, category: staircase, colour: grey, x: 0.0, y: 4.95, heading: 180,
     size: [1.4, 2.0, 2.0]}
  - {id: hallway-window, category: window, x: -0.95, y: 4.9, heading: 90,
     size: [1.4, 0.1, 2.1]}

  # --- the office, seen through its doorway
  - {id: office-bookshelf, category: bookshelf, x: -3.97, y: -0.4, heading: 90}
  - {id: office-desk, category: desk, colour: wood, x: -2.8, y: 1.6, size: [1.4, 0.7, 0.75]}
  - {id: office-chair, category: chair, colour: blue, x: -2.8, y: 0.85, heading: 0}
  - {id: office-sofa, category: sofa, colour: dark_grey, x: -2.6, y: -1.02, heading: 0,
     size: [1.6, 0.8, 0.85]}

  # --- the storage room, seen through its doorway
  - {id: storage-cabinet, category: cabinet, colour: grey, x: 3.92, y: 0.5, heading: 270}
  - {id: storage-box-a, category: box, x: 2.6, y: -0.9, heading: 10}
  - {id: storage-box-b, category: box, x: 3.4, y: -0.95, heading: -5, size: [0.6, 0.45, 0.5]}
  - {id: storage-trash-can, category: trash_can, colour: grey, x: 1.5, y: 1.75}
