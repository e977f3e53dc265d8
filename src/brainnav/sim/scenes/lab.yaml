name: lab
description: "A laboratory: desks, chairs, cabinet, boxes, a window, the main door"
start: {x: 0.0, y: 0.0, heading: 0}
rooms:
  - name: laboratory
    x: -4.0
    y: -2.0
    width: 8.0
    depth: 8.0
    doors:
      - {side: south, offset: 6.0, width: 1.0}
objects:
  - {id: trash-can, category: trash_can, colour: blue, x: 2.0, y: 3.0}
  - {id: table, category: table, x: -2.0, y: 3.0}
  - {id: flowerpot, category: flowerpot, x: -2.0, y: 3.0, placed_on: table}
  - {id: chair-a, category: chair, colour: blue, x: -2.0, y: 2.2, heading: 0}
  - {id: cabinet, category: cabinet, x: -3.5, y: 4.5, heading: 90}
  - {id: box-a, category: box, x: 1.5, y: 1.0}
  - {id: window, category: window, x: 0.0, y: 5.95, heading: 180}
  - {id: main-door, category: door, name: main door, x: 3.95, y: 2.0, heading: 270}
  - {id: plant, category: plant, x: 3.3, y: 5.3}
  - {id: intersection, category: intersection, name: intersection at the centre of the lab, x: 0.0, y: 2.0}
persons:
  - {id: person, waypoints: [[-1, 0], [-1, 4]], speed: 0.4}
