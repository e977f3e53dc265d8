"""The true geometry the relation tasks are generated from (brainnav.tasks.landmarks): the
goal strictly so, every other instance not even loosely."""

from __future__ import annotations

from brainnav.tasks import landmarks

START = (0.0, 0.0)
SOFA = (0.0, 4.0)  # straight ahead of the start


def test_sides_are_seen_from_the_start() -> None:
    assert landmarks.on_side((0.0, 5.0), SOFA, START, "behind", strict=True)
    assert landmarks.on_side((0.0, 3.0), SOFA, START, "in_front_of", strict=True)
    assert landmarks.on_side((-1.0, 4.0), SOFA, START, "left_of", strict=True)
    assert landmarks.on_side((1.0, 4.1), SOFA, START, "right_of", strict=True)
    # a diagonal is no clear side, though loosely it is on both
    corner = (0.9, 4.9)
    assert not landmarks.on_side(corner, SOFA, START, "behind", strict=True)
    assert landmarks.on_side(corner, SOFA, START, "behind", strict=False)
    assert landmarks.on_side(corner, SOFA, START, "right_of", strict=False)


def test_no_side_of_what_is_too_far_stacked_or_at_the_start() -> None:
    assert not landmarks.on_side((0.0, 5.6), SOFA, START, "behind", strict=True)  # 1.6 m
    assert landmarks.on_side((0.0, 5.6), SOFA, START, "behind", strict=False)
    assert not landmarks.on_side((0.0, 4.3), SOFA, START, "behind", strict=True)  # on it
    assert landmarks.on_side((0.0, 3.8), SOFA, START, "behind", strict=False)  # touching
    assert not landmarks.on_side((0.0, 2.0), (0.0, 1.0), START, "behind", strict=True)


def test_between_the_middle_of_two_landmarks() -> None:
    a, b = (0.0, 4.0), (3.0, 4.0)
    assert landmarks.between((1.5, 4.3), a, b, strict=True)
    assert not landmarks.between((0.4, 4.0), a, b, strict=True)  # at one end
    assert landmarks.between((0.4, 4.0), a, b, strict=False)
    assert not landmarks.between((1.5, 6.0), a, b, strict=False)  # well off the line
    assert not landmarks.between((1.5, 4.0), a, (9.0, 4.0), strict=True)  # 9 m apart


def test_closest_and_farthest_by_a_margin() -> None:
    window = [(5.0, 0.0)]
    assert landmarks.clearly_extreme((4.0, 0.0), [(0.0, 1.0)], window, "closest")
    assert not landmarks.clearly_extreme((4.0, 0.0), [(3.5, 1.5)], window, "closest")
    assert landmarks.clearly_extreme((0.0, 1.0), [(4.0, 0.0)], window, "farthest")
    assert not landmarks.clearly_extreme((0.0, 1.0), [(1.0, 0.0)], window, "farthest")
    assert not landmarks.clearly_extreme((4.0, 0.0), [], window, "closest")
