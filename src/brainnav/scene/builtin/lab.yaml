# The laboratory of the paper's lab experiments: two aisles cross at a taped intersection in
# the middle of the room; desks, chairs, cabinets and boxes stand in the four quarters.
# Room interior: x -3.95..3.95, y -0.95..4.95. Aisles: x -0.8..0.8 and y 1.2..2.8.
name: lab
description: "A laboratory: two aisles crossing at a taped intersection, desks, chairs, cabinets, boxes, a window and the main door"
wall_height: 2.6
floor_colour: light_grey
start: {x: 0.0, y: 0.2, heading: 0}
rooms:
  - {name: laboratory, x: -4.0, y: -1.0, width: 8.0, depth: 6.0}
areas:
  - {name: laboratory, category: room, x: -4.0, y: -1.0, width: 8.0, depth: 6.0}
objects:
  # the crossing of the two aisles, marked with yellow floor tape
  - {id: intersection, category: intersection, colour: yellow,
     name: intersection at the centre of the lab, x: 0.0, y: 2.0}

  # north-west quarter: the table with the flowerpot, its chair, the window above
  - {id: table, category: table, colour: wood, x: -2.6, y: 3.9}
  - {id: flowerpot, category: flowerpot, x: -2.75, y: 3.9, placed_on: table}
  - {id: chair-table, category: chair, colour: blue, x: -2.6, y: 3.05, heading: 0}
  - {id: window, category: window, x: -1.3, y: 4.95, heading: 180}
  # the blue trash can at the north end of the long aisle, beyond the intersection
  - {id: trash-can, category: trash_can, colour: blue, x: 0.0, y: 4.4}

  # the cabinet on the left front side of the start (bearing about -57 deg), and another on
  # the right front side (about +45 deg)
  - {id: cabinet-left, category: cabinet, colour: grey, x: -3.72, y: 2.6, heading: 90}
  - {id: cabinet-right, category: cabinet, colour: grey, x: 3.72, y: 3.9, heading: 270}

  # north-east quarter: a long desk with a row of chairs in front of it, right of the centre
  - {id: desk-long, category: desk, colour: white, x: 2.1, y: 4.15, size: [2.2, 0.7, 0.75]}
  - {id: chair-row, category: chair_row, colour: dark_grey, name: row of chairs, x: 2.1,
     y: 3.15, heading: 0, count: 4}
  # the laboratory's main door, at the east end of the cross aisle
  - {id: main-door, category: door, colour: brown, name: main door, x: 3.95, y: 2.0,
     heading: 270}

  # south-west quarter: a box and a chair with free floor between them, a bookshelf
  - {id: box, category: box, x: -2.1, y: -0.5, heading: 90}
  - {id: chair-box, category: chair, colour: red, x: -2.1, y: 1.0, heading: 90}
  - {id: bookshelf, category: bookshelf, x: -3.77, y: 0.2, heading: 90}

  # south-east quarter: a desk and chair, a backpack, a grey trash can and a plant
  - {id: desk, category: desk, colour: wood, x: 2.4, y: -0.4, size: [1.4, 0.7, 0.75]}
  - {id: chair-desk, category: chair, colour: blue, x: 2.4, y: 0.4, heading: 180}
  - {id: backpack, category: backpack, colour: black, x: 1.45, y: 0.5, heading: 20}
  - {id: trash-can-grey, category: trash_can, colour: grey, x: 3.6, y: -0.6}
  - {id: plant, category: plant, x: 3.55, y: 0.8}

# An obstacle appears in the long aisle just beyond the intersection once the robot reaches
# the intersection, between it and the blue trash can: turning left goes round it.
dynamic_obstacles:
  - id: obstacle
    category: box
    colour: brown
    size: [0.6, 0.45, 0.5]
    x: 0.0
    y: 3.3
    trigger: {near: [0.0, 2.0], radius: 1.2}
