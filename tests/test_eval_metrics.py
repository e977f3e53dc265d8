"""Each metric against hand-computed cases."""

from __future__ import annotations

import math

import numpy as np
import pytest

from brainnav.eval import metrics as m


def test_navigation_error_and_length() -> None:
    path = np.array([[0.0, 0.0], [3.0, 0.0], [3.0, 4.0]])
    assert m.navigation_error(path, (3.0, 5.0)) == pytest.approx(1.0)
    assert m.trajectory_length(path) == pytest.approx(7.0)


def test_ne_exactly_at_the_radius_succeeds() -> None:
    path = np.array([[0.0, 0.0], [2.0, 0.0]])
    assert m.navigation_error(path, (3.0, 0.0)) == pytest.approx(1.0)
    assert m.success(path, (3.0, 0.0), radius=1.0)
    assert not m.success(path, (3.0001, 0.0), radius=1.0)
    assert m.oracle_success(path, (3.0, 0.0), radius=1.0)


def test_an_agent_that_never_stops_fails_but_may_oracle_succeed() -> None:
    path = np.array([[0.0, 0.0], [1.0, 0.0], [5.0, 0.0]])
    assert not m.success(path, (1.0, 0.0), stopped=False)
    assert not m.success(path, (5.0, 0.0), stopped=False)
    assert m.oracle_success(path, (1.0, 0.0))
    assert m.spl(m.success(path, (5.0, 0.0), stopped=False), 5.0, 5.0) == 0.0


def test_empty_paths() -> None:
    empty = np.zeros((0, 2))
    assert m.navigation_error(empty, (0, 0)) == math.inf
    assert m.trajectory_length(empty) == 0.0
    assert m.trajectory_length([[1.0, 1.0]]) == 0.0
    assert not m.success(empty, (0, 0))
    assert not m.oracle_success(empty, (0, 0))
    assert m.ndtw(empty, [[0, 0], [1, 0]]) == 0.0
    assert m.ndtw([[0, 0]], empty) == 0.0
    assert m.sdtw(empty, [[0, 0]], (0, 0)) == 0.0
    assert not m.revisits([])


def test_spl_cases() -> None:
    assert m.spl(True, 4.0, 5.0) == pytest.approx(0.8)
    assert m.spl(False, 4.0, 5.0) == 0.0
    # a path shorter than the geodesic (the grid's discretisation): capped at 1
    assert m.spl(True, 4.0, 3.9) == pytest.approx(1.0)
    assert m.spl(True, 0.0, 0.0) == 1.0  # started inside the goal region and stayed
    assert m.spl(True, 0.0, 2.0) == 0.0
    assert m.spl(True, math.inf, 2.0) == 0.0


def test_dtw_ndtw_sdtw_by_hand() -> None:
    reference = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]])
    assert m.dtw(reference, reference) == 0.0
    assert m.ndtw(reference, reference) == 1.0
    shifted = reference + np.array([0.0, 0.5])
    # every point matches its twin at 0.5 m: DTW 1.5, |R| = 3
    assert m.dtw(shifted, reference) == pytest.approx(1.5)
    assert m.ndtw(shifted, reference, threshold=1.0) == pytest.approx(math.exp(-0.5))
    assert m.ndtw(shifted, reference, threshold=2.0) == pytest.approx(math.exp(-0.25))
    assert m.sdtw(shifted, reference, (2.0, 0.0)) == pytest.approx(math.exp(-0.5))
    assert m.sdtw(shifted, reference, (5.0, 0.0)) == 0.0
    # a repeated point costs nothing extra when it matches the same reference point
    assert m.dtw([[0, 0], [0, 0], [1, 0], [2, 0]], reference) == 0.0


def test_revisits() -> None:
    assert not m.revisits([1, 1, 2, 2, 3])  # staying put (turning) is not a revisit
    assert m.revisits([1, 2, 1])
    assert m.revisits([(0, 0), (0, 1), (0, 2), (0, 1)])


def test_follow_success() -> None:
    path = np.array([[0.0, 0.0], [0.0, 1.0], [0.0, 2.0], [0.0, 3.0], [0.0, 4.0]])
    person = path + np.array([0.0, 1.0])  # one metre ahead all along: 0.75 m from the body
    assert m.follow_success(path, person)
    assert not m.follow_success(path, person, stopped=False)
    assert not m.follow_success(path, person + np.array([0.0, 5.0]))  # never reached
    assert not m.follow_success(path[:2], person[:2])  # too short a following
    far_at_end = person.copy()
    far_at_end[-1] = (0.0, 9.0)
    assert not m.follow_success(path, far_at_end)


def test_densify() -> None:
    dense = m.densify([[0.0, 0.0], [0.0, 0.0], [2.0, 0.0]], 0.5)
    assert len(dense) == 5
    assert m.trajectory_length(dense) == pytest.approx(2.0)


def _row(**values: object) -> m.EpisodeMetrics:
    base = dict(run_dir="x", task="t", category="path", scene="lab", agent="a", trial=0,
                seed=0, hallucination=0.0, success=False, oracle_success=False,
                navigation_error=1.0, steps=4, path_length=2.0, shortest_length=1.0, spl=0.0,
                ndtw=0.5, sdtw=0.0, backtracked=False, collisions=0, decision_calls=4,
                model_calls=0, tokens=0, cost=0.0, wall_time=0.1, stopped=True,
                reason="stopped", finished=True)
    base.update(values)
    return m.EpisodeMetrics(**base)  # type: ignore[arg-type]


def test_aggregate_btr_bscr() -> None:
    rows = [_row(success=True, spl=1.0, backtracked=True),
            _row(backtracked=True), _row(success=True, spl=0.5),
            _row(navigation_error=math.inf)]
    summary = m.aggregate(rows)
    assert summary["SR"] == pytest.approx(50.0)
    assert summary["SPL"] == pytest.approx(37.5)
    assert summary["BTR"] == pytest.approx(50.0)
    assert summary["BSCR"] == pytest.approx(50.0)
    assert summary["NE"] == pytest.approx(1.0)  # the infinite error is left out
    assert m.aggregate([])["episodes"] == 0
    again = m.EpisodeMetrics.from_dict(rows[0].to_dict())
    assert again == rows[0]


def test_metrics_json_reads_back_missing_figures_as_nan() -> None:
    # json.dumps writes NaN as NaN but a JSON writer may give null (an episode with no
    # record has no SPL or nDTW): every float field comes back as a float, so tables work
    data = _row().to_dict()
    data.update(spl=None, ndtw=None, sdtw="nan", navigation_error="inf", path_length=None)
    row = m.EpisodeMetrics.from_dict(data)
    assert math.isnan(row.spl) and math.isnan(row.ndtw) and math.isnan(row.sdtw)
    assert row.navigation_error == math.inf and math.isnan(row.path_length)
    assert m.aggregate([row, _row(success=True, spl=1.0)])["SPL"] == pytest.approx(100.0)


def test_ndtw_sdtw_reproduce_the_reference_doctest() -> None:
    # The doctest of Ilharco et al.'s reference implementation (google-research r4r/dtw.py,
    # threshold d_th = 3 m): on a 3 x 4 grid graph, DTW 3.0 and nDTW = SDTW = exp(-0.25).
    prediction = [(0, 0), (1, 0), (2, 0), (3, 0)]
    reference = [(0, 0), (1, 0), (2, 1), (3, 2)]
    assert m.dtw(prediction, reference) == pytest.approx(3.0)
    assert m.ndtw(prediction, reference, threshold=3.0) == pytest.approx(0.77880078307140488)
    assert m.sdtw(prediction, reference, goal=reference[-1], radius=3.0,
                  threshold=3.0) == pytest.approx(0.77880078307140488)
    # Its last case, SDTW(prediction[:2]) = 0, measures distances as shortest paths on the
    # grid graph: (1, 0) to (3, 2) is 4 hops > 3, a failure. Here distances are Euclidean
    # in the plane, 2.83 m <= 3 m, so the same stop succeeds; the convention differs there.
    assert m.sdtw(prediction[:2], reference, goal=reference[-1], radius=3.0,
                  threshold=3.0) > 0.0
    assert m.sdtw(prediction[:2], reference, goal=reference[-1], radius=2.8,
                  threshold=3.0) == 0.0
