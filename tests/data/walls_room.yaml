# A test room for walls, corners and "under" (issue 23, item 1; tests/test_relation_places.py).
# Interior x -3.45..3.45, y -0.95..4.95; the robot starts at the origin facing +y.
# Two grey trash cans alike: one in the open near the start, one in the far north-east corner.
# Two brown boxes alike: one on the floor near the start, one under the table by the west wall.
name: walls-room
description: "A room with a trash can in the open and one in the corner, a box in the open and one under a table"
wall_height: 2.5
floor_colour: light_grey
start: {x: 0.0, y: 0.0, heading: 0}
rooms:
  - {name: room, x: -3.5, y: -1.0, width: 7.0, depth: 6.0, wall_colour: beige}
objects:
  - {id: can-open, category: trash_can, colour: grey, x: 1.0, y: 1.6}
  - {id: can-corner, category: trash_can, colour: grey, x: 3.2, y: 4.7}
  - {id: box-open, category: box, colour: brown, x: -1.0, y: 1.5, heading: 0}
  - {id: table, category: table, colour: white, x: -2.2, y: 3.6, heading: 0}
  - {id: box-under, category: box, colour: brown, x: -2.2, y: 3.6, heading: 0}
