"""The metric conventions side by side (docs/metrics.md, "Conventions"): the reference nDTW /
SDTW of Ilharco et al. (2019) and R2R's ``eval.py`` reproduced with our own functions on
connectivity graphs written here, the paper's 1 m inclusive against R2R's 3 m strict, and
the distance measured to the footprint's edge or to the object's centre."""

from __future__ import annotations

import json
import math
from typing import Any

import networkx as nx
import numpy as np
import pytest

from brainnav.eval import metrics as m
from brainnav.eval.run import _plain

# ------------------------------------------------------------ Ilharco et al.'s doctest


def _graph_distance(graph: nx.Graph) -> m.Distance:
    """Shortest-path metres between two nodes (all pairs, as both reference codes do)."""
    table = dict(nx.all_pairs_dijkstra_path_length(graph))
    return lambda a, b: float(table[a][b])


#: The doctest's example: nodes of a 3 x 4 grid graph (unit edges), d_th = 3.
PREDICTION = [(0, 0), (1, 0), (2, 0), (3, 0)]
REFERENCE = [(0, 0), (1, 0), (2, 1), (3, 2)]


def test_dtw_ndtw_sdtw_reproduce_the_reference_doctest_on_its_graph() -> None:
    grid = _graph_distance(nx.grid_graph([3, 4]))
    assert m.dtw(PREDICTION, REFERENCE, distance=grid) == pytest.approx(3.0)
    assert m.ndtw(PREDICTION, REFERENCE, threshold=3.0, distance=grid) == pytest.approx(
        0.77880078307140488)
    # its SDTW: the end within d_th of the reference's end, inclusive
    assert m.sdtw(PREDICTION, REFERENCE, goal=REFERENCE[-1], radius=3.0, threshold=3.0,
                  distance=grid) == pytest.approx(0.77880078307140488)
    # (1, 0) is 4 hops from (3, 2): no success, SDTW 0, as the doctest's last line says
    assert m.sdtw(PREDICTION[:2], REFERENCE, goal=REFERENCE[-1], radius=3.0, threshold=3.0,
                  distance=grid) == 0.0
    assert m.ndtw(PREDICTION[:2], REFERENCE, threshold=3.0, distance=grid) > 0.0


def test_the_same_example_in_the_plane_differs_only_where_the_graph_bends() -> None:
    # Euclidean positions give the same DTW (every matched pair is at most one grid step
    # apart or on a straight line) ...
    assert m.dtw(PREDICTION, REFERENCE) == pytest.approx(3.0)
    assert m.ndtw(PREDICTION, REFERENCE, threshold=3.0) == pytest.approx(0.77880078307140488)
    # ... but (1, 0) is 2.83 m from (3, 2) in the plane: inside d_th, so SDTW is not 0
    assert m.sdtw(PREDICTION[:2], REFERENCE, goal=REFERENCE[-1], radius=3.0,
                  threshold=3.0) > 0.0


def test_ndtw_at_1_m_is_the_cube_of_ndtw_at_3_m() -> None:
    path = np.array([[0.0, 0.3], [0.5, 0.6], [1.0, 0.2], [1.5, -0.4]])
    reference = np.array([[0.0, 0.0], [0.5, 0.0], [1.0, 0.0], [1.5, 0.0]])
    at_1, at_3 = m.ndtw(path, reference), m.ndtw(path, reference, threshold=m.R2R_RADIUS)
    assert at_1 == pytest.approx(at_3 ** 3)
    assert at_1 < at_3 < 1.0  # the tighter threshold punishes the same deviation more


# ------------------------------------------------------------- R2R's eval.py conventions
#: A small connectivity graph, R2R-style: viewpoints at positions (metres), edges weighted
#: by the Euclidean distance between their ends. b and e are 2 m apart through a wall with
#: no edge: 6 m apart on the graph.
POSITIONS: dict[str, tuple[float, float]] = {
    "a": (0.0, 0.0), "b": (2.0, 0.0), "c": (4.0, 0.0), "d": (4.0, 2.0), "e": (2.0, 2.0),
    "f": (6.0, 0.0), "h": (2.0, 5.0)}
EDGES = [("a", "b"), ("b", "c"), ("c", "d"), ("d", "e"), ("c", "f"), ("e", "h")]
START, GOAL = "a", "e"


def _nav_graph() -> nx.Graph:
    graph = nx.Graph()
    for u, v in EDGES:
        graph.add_edge(u, v, weight=math.dist(POSITIONS[u], POSITIONS[v]))
    return graph


#: trajectory (viewpoints, a repeated one is a turn in place) -> the figures R2R's
#: Evaluation._score_item and score() give, worked out by hand on the graph above:
#: (NE, oracle success, TL in metres, trajectory steps, success, SPL)
R2R_CASES: list[tuple[list[str], tuple[float, bool, float, int, bool, float]]] = [
    (["a", "b", "c", "d", "e"], (0.0, True, 8.0, 4, True, 1.0)),
    # stops at b: 2 m from e in the plane, 6 m on the graph: a failure for R2R
    (["a", "a", "b"], (6.0, False, 2.0, 2, False, 0.0)),
    # passes d (2 m from e) and turns back to c (4 m): oracle success only
    (["a", "b", "c", "d", "c"], (4.0, True, 8.0, 4, False, 0.0)),
    # ends at h, exactly 3 m from e: R2R's `< error_margin` fails it
    (["a", "b", "c", "d", "e", "h"], (3.0, True, 11.0, 5, False, 0.0)),
    # a detour to f and back: success, SPL = 8 / 12
    (["a", "b", "c", "f", "c", "d", "e"], (0.0, True, 12.0, 6, True, 8.0 / 12.0)),
]


def _score(path: list[str], distance: m.Distance) -> tuple[float, bool, float, int, bool,
                                                            float]:
    """One trajectory scored with brainnav's functions on R2R's conventions."""
    error = m.navigation_error(path, GOAL, distance)
    ok = m.success(path, GOAL, m.R2R_RADIUS, strict=True, distance=distance)
    length = m.trajectory_length(path, distance)
    shortest = distance(START, GOAL)  # SPL's l: the graph's shortest path start -> goal
    return (error, m.oracle_success(path, GOAL, m.R2R_RADIUS, strict=True, distance=distance),
            length, len(path) - 1, ok, m.spl(ok, shortest, length))


@pytest.mark.parametrize(("path", "expected"), R2R_CASES)
def test_r2r_eval_conventions_on_a_connectivity_graph(
        path: list[str], expected: tuple[float, bool, float, int, bool, float]) -> None:
    scored = _score(path, _graph_distance(_nav_graph()))
    assert scored[0] == pytest.approx(expected[0])
    assert scored[1:2] == expected[1:2]
    assert scored[2] == pytest.approx(expected[2])
    assert scored[3:5] == expected[3:5]
    assert scored[5] == pytest.approx(expected[5])


def test_r2r_summary_over_the_cases() -> None:
    # score(): success_rate and oracle_rate are shares of NE / oracle error below 3 m
    distance = _graph_distance(_nav_graph())
    scored = [_score(path, distance) for path, _ in R2R_CASES]
    assert np.mean([s[0] for s in scored]) == pytest.approx((0 + 6 + 4 + 3 + 0) / 5)
    assert np.mean([s[4] for s in scored]) == pytest.approx(2 / 5)
    assert np.mean([s[1] for s in scored]) == pytest.approx(4 / 5)
    assert np.mean([s[5] for s in scored]) == pytest.approx((1 + 8 / 12) / 5)
    # the same through EpisodeMetrics and aggregate(): SR_3m and OSR_3m in percent
    rows = [_row(success_3m=s[4], oracle_success_3m=s[1]) for s in scored]
    summary = m.aggregate(rows)
    assert summary["SR_3m"] == pytest.approx(40.0)
    assert summary["OSR_3m"] == pytest.approx(80.0)


def test_the_boundary_counts_for_the_paper_not_for_r2r() -> None:
    distance = _graph_distance(_nav_graph())
    ends_at_h = ["a", "b", "c", "d", "e", "h"]  # exactly 3 m from e
    assert m.success(ends_at_h, GOAL, 3.0, distance=distance)  # inclusive, the paper's way
    assert not m.success(ends_at_h, GOAL, 3.0, strict=True, distance=distance)
    assert m.within(1.0, m.PAPER_RADIUS) and not m.within(1.0, m.PAPER_RADIUS, strict=True)
    # float noise at the boundary counts against arriving either way
    assert not m.within(3.0 + 1e-12, 3.0, strict=True)
    assert m.within(1.0 + 1e-12, 1.0)


def test_euclidean_and_graph_distances_disagree_through_a_wall() -> None:
    distance = _graph_distance(_nav_graph())
    stops_at_b = ["a", "a", "b"]
    points = np.array([POSITIONS[n] for n in stops_at_b])
    # in continuous space (ours, VLN-CE's) the stop 2 m from the goal through the wall
    # succeeds at 3 m; on R2R's graph it is 6 m away and fails
    assert m.success(points, POSITIONS[GOAL], 3.0, strict=True)
    assert not m.success(stops_at_b, GOAL, 3.0, strict=True, distance=distance)
    assert m.navigation_error(points, POSITIONS[GOAL]) == pytest.approx(2.0)
    assert m.trajectory_length(points) == pytest.approx(2.0)  # the turn in place adds 0


# --------------------------------------------------------------- metrics.json and means
def _row(**values: Any) -> m.EpisodeMetrics:
    base: dict[str, Any] = dict(
        run_dir="x", task="t", category="path", scene="lab", agent="a", trial=0, seed=0,
        hallucination=0.0, success=False, oracle_success=False, navigation_error=1.0,
        steps=4, path_length=2.0, shortest_length=1.0, spl=0.0, ndtw=0.5, sdtw=0.0,
        backtracked=False, collisions=0, decision_calls=4, model_calls=0, tokens=0,
        cost=0.0, wall_time=0.1, stopped=True, reason="stopped", finished=True)
    base.update(values)
    return m.EpisodeMetrics(**base)


def test_old_metrics_json_without_the_3m_fields_reads_back() -> None:
    new = _row(success=True, success_3m=True, oracle_success_3m=True, ndtw_3m=0.8,
               sdtw_3m=0.8)
    old = new.to_dict()
    for key in ("success_3m", "oracle_success_3m", "ndtw_3m", "sdtw_3m", "success_distance"):
        old.pop(key)
    read = m.EpisodeMetrics.from_dict(json.loads(json.dumps(_plain(old))))
    assert read.success_3m is None and read.oracle_success_3m is None
    assert math.isnan(read.ndtw_3m) and math.isnan(read.sdtw_3m)
    assert read.success_distance == "edge"
    assert math.isnan(m.aggregate([read])["SR_3m"])  # unknown, not 0 %
    # mixed with new rows, the 3 m means are over the rows that have them
    summary = m.aggregate([read, new, _row(success_3m=False, oracle_success_3m=True,
                                           ndtw_3m=0.4, sdtw_3m=0.0)])
    assert summary["SR_3m"] == pytest.approx(50.0)
    assert summary["OSR_3m"] == pytest.approx(100.0)
    assert summary["nDTW_3m"] == pytest.approx(60.0)
    assert summary["SDTW_3m"] == pytest.approx(40.0)
    assert summary["SR"] == pytest.approx(100 * 2 / 3)  # the paper's SR over all three
    # a new row survives the JSON round trip, NaN written as null
    assert m.EpisodeMetrics.from_dict(json.loads(json.dumps(_plain(new.to_dict())))) == new


def test_tl_in_steps_and_in_metres_are_both_aggregated() -> None:
    summary = m.aggregate([_row(steps=4, path_length=2.0), _row(steps=6, path_length=3.0)])
    assert summary["TL_steps"] == pytest.approx(5.0)  # the paper's TL
    assert summary["TL_m"] == pytest.approx(2.5)  # R2R's trajectory_lengths


def test_the_geodesic_spl_is_aggregated_beside_the_lattice_one() -> None:
    from dataclasses import replace

    from brainnav.eval.metrics import EpisodeMetrics, aggregate

    base = EpisodeMetrics(run_dir="r", task="t", category="path", scene="lab", agent="a",
                          trial=0, seed=0, hallucination=0.0, success=True,
                          oracle_success=True, navigation_error=0.5, steps=4, path_length=2.0,
                          shortest_length=1.5, spl=1.0, ndtw=0.9, sdtw=0.9, backtracked=False,
                          collisions=0, decision_calls=4, model_calls=0, tokens=0, cost=0.0,
                          wall_time=1.0, stopped=True, reason="stopped", finished=True)
    rows = [replace(base, spl_geodesic=0.75), replace(base, spl_geodesic=0.25)]
    figures = aggregate(rows)
    assert figures["SPL"] == 100.0 and figures["SPL_geodesic"] == 50.0
    assert math.isnan(aggregate([base])["SPL_geodesic"])  # old rows: no geodesic SPL
