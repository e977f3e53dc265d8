"""The coordinate map: places on a grid of step-length cells, with ids that grow.

The paper: after each step, four candidate points around the current place,
(x_i, y_i) = (x_c + dx_i, y_c + dy_i) with theta_i = (theta + 90 i) mod 360. Unlike the paper's
own code, a cell keeps its id: coming back to the same position is coming back to the same
place (loop closure).
"""

from __future__ import annotations

from brainnav.types import normalize_heading

Cell = tuple[int, int]

#: Grid step of each quarter heading: 0 = +y, 90 = +x, 180 = -y, 270 = -x.
QUARTER_STEPS: dict[int, Cell] = {0: (0, 1), 90: (1, 0), 180: (0, -1), 270: (-1, 0)}


def quarter(heading: float) -> int:
    """A heading snapped to the nearest multiple of 90 degrees."""
    return round(normalize_heading(heading) / 90.0) % 4 * 90


def candidate_headings(heading: float) -> tuple[float, float, float, float]:
    """theta_i = (theta + 90 i) mod 360 for the front, right, back and left views."""
    front, right, back, left = (normalize_heading(heading + 90.0 * i) for i in range(4))
    return front, right, back, left


def cell_of(x: float, y: float, step_length: float) -> Cell:
    """The cell a position falls in (cells are centred on multiples of the step length)."""
    return (round(x / step_length), round(y / step_length))


def cell_position(cell: Cell, step_length: float) -> tuple[float, float]:
    """The centre of a cell, in metres."""
    return (cell[0] * step_length, cell[1] * step_length)


def neighbour(cell: Cell, heading: float) -> Cell:
    """The cell one step from ``cell`` along a heading (snapped to a quarter)."""
    dx, dy = QUARTER_STEPS[quarter(heading)]
    return (cell[0] + dx, cell[1] + dy)


class CoordinateMap:
    def __init__(self, step_length: float) -> None:
        self.step_length = step_length
        self._ids: dict[Cell, int] = {}
        self._cells: dict[int, Cell] = {}

    def cell_of(self, x: float, y: float) -> Cell:
        return cell_of(x, y, self.step_length)

    def place_at(self, cell: Cell, new_id: int) -> tuple[int, bool]:
        """The id of the place at a cell, giving it ``new_id`` if it has none; (id, created)."""
        if cell in self._ids:
            return self._ids[cell], False
        self._ids[cell] = new_id
        self._cells[new_id] = cell
        return new_id, True

    def cell(self, place: int) -> Cell | None:
        return self._cells.get(place)

    def position(self, place: int) -> tuple[float, float] | None:
        cell = self._cells.get(place)
        return None if cell is None else cell_position(cell, self.step_length)

    def __len__(self) -> int:
        return len(self._ids)
