"""The tables of the paper-protocol and ablation suites, for the evaluation's summary.md.

``paper-protocol``: the paper's two tables (Tables "single-command" and "complex
instruction"): per category NE (m), TL (steps), SR and SPL (percent), one row per agent, with
the paper's split as a last column group (simple: path and targeted search; complex:
multi-step, avoidance, multi-target, interaction), and the episodes each cell holds.

``ablation``: per kind of ablation task (orientation, loop, memory, repeat) and agent: SR,
SPL, TL in steps and decision calls; the repeated tasks also on trial 1 and on trials 2-3
apart (what reuse of experience changes), with the trial counted from 1.

:func:`suite_sections` picks what applies from the task ids of the rows, so the report needs
no word of which suite ran.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

from brainnav.eval.agents import label
from brainnav.eval.metrics import EpisodeMetrics, aggregate
from brainnav.eval.table import PER_EPISODE, cell_intervals, episodes_text, with_interval
from brainnav.eval.table import fmt as _fmt
from brainnav.tasks.paper_protocol import COMPLEX, GROUPS, SIMPLE, is_protocol_task
from brainnav.tasks.task import CATEGORY_NAMES

NAMES = {**CATEGORY_NAMES, "simple": "Simple (all)", "complex": "Complex (all)"}
#: The paper's metric columns, in its order: (aggregate key, header, digits).
COLUMNS = (("NE", "NE↓", 2), ("TL_steps", "TL↓", 2), ("SR", "SR↑", 1), ("SPL", "SPL↑", 1))
ABLATION_PREFIX = "abl-"
#: The figures a cell shows with its 95 % interval (SR: Wilson; SPL: bootstrap).
WITH_INTERVAL = ("SR", "SPL")


def _spread(rows: Sequence[EpisodeMetrics]) -> dict[str, tuple[float, float]]:
    """95 % intervals of SR (Wilson) and SPL (bootstrap, from two episodes) over a cell's
    counted episodes, as the main tables draw them."""
    return cell_intervals([r for r in rows if r.counted],
                          {k: PER_EPISODE[k] for k in WITH_INTERVAL})


def _figure(cell: dict[str, float], spread: dict[str, tuple[float, float]], key: str,
            digits: int) -> str:
    if key in WITH_INTERVAL:
        return with_interval(cell.get(key), spread.get(key), digits)
    return _fmt(cell.get(key), digits)


def _table(header: list[str], lines: list[list[str]]) -> list[str]:
    return ["| " + " | ".join(header) + " |", "|" + "---|" * len(header),
            *["| " + " | ".join(line) + " |" for line in lines]]


def _cell(rows: Sequence[EpisodeMetrics], agent: str, keep: Callable[[EpisodeMetrics], bool]
          ) -> tuple[dict[str, float], dict[str, tuple[float, float]]]:
    """A cell's aggregate and its SR/SPL intervals."""
    mine = [r for r in rows if r.agent == agent and keep(r)]
    return aggregate(mine), _spread(mine)


def _column(column: str) -> Callable[[EpisodeMetrics], bool]:
    """Rows of a category, or of a group's categories ("simple", "complex")."""
    members = GROUPS.get(column, (column,))
    return lambda r: r.category in members


def group_table(rows: Sequence[EpisodeMetrics], agents: Sequence[str],
                categories: tuple[str, ...], group: str) -> list[str]:
    """One of the paper's tables: its categories, then the group's column, per agent."""
    columns = (*categories, group)
    header = ["Method"] + [f"{NAMES[c]} {h}" for c in columns for _, h, _ in COLUMNS]
    lines, counts = [], []
    for agent in agents:
        cells = [_cell(rows, agent, _column(c)) for c in columns]
        lines.append([label(agent)] + [_figure(cell, spread, key, digits)
                                       if cell.get("episodes") else "-"
                                       for cell, spread in cells
                                       for key, _, digits in COLUMNS])
        counts.append([label(agent)] + [episodes_text(cell) for cell, _ in cells])
    return [*_table(header, lines), "", "Episodes per cell:", "",
            *_table(["Method", *(NAMES[c] for c in columns)], counts)]


def protocol_markdown(rows: Sequence[EpisodeMetrics], agents: Sequence[str]) -> list[str]:
    """The paper-protocol section of summary.md (lines)."""
    mine = [r for r in rows if is_protocol_task(r.task)]
    tasks = {r.task for r in mine}
    trials = {r.trial for r in mine}
    return ["## The paper's protocol", "",
            f"{len(tasks)} instructions x {len(trials)} trials on procedural buildings "
            "(docs/metrics.md, \"The paper's protocol\"); NE in metres, TL in steps, SR and "
            "SPL in percent with their 95 % interval over the cell's episodes (SR: Wilson score; "
            "SPL: bootstrap); "
            "episodes the infrastructure ended are in no cell (refused instructions and "
            "exceptions in BrainNav's own code count as failures).", "",
            "### Simple instructions", "", *group_table(mine, agents, SIMPLE, "simple"), "",
            "### Complex instructions", "", *group_table(mine, agents, COMPLEX, "complex"),
            ""]


def ablation_kind(task_id: str | None) -> str | None:
    """The kind of an ablation suite task from its id (``abl-<kind>-<n>``)."""
    if not task_id or not task_id.startswith(ABLATION_PREFIX):
        return None
    return task_id[len(ABLATION_PREFIX):].rsplit("-", 1)[0]


def _ablation_lines(rows: Sequence[EpisodeMetrics], agents: Sequence[str], kind: str,
                    trials: str, keep: Callable[[EpisodeMetrics], bool]) -> list[list[str]]:
    lines = []
    for agent in agents:
        cell, spread = _cell(rows, agent,
                             lambda r: ablation_kind(r.task) == kind and keep(r))
        if not cell.get("episodes"):
            continue
        lines.append([kind, trials, label(agent), episodes_text(cell),
                      _figure(cell, spread, "SR", 1), _figure(cell, spread, "SPL", 1),
                      _fmt(cell["TL_steps"], 2),
                      _fmt(cell["decision_calls"], 2)])
    return lines


def ablation_markdown(rows: Sequence[EpisodeMetrics], agents: Sequence[str]) -> list[str]:
    """The ablation-suite section of summary.md (lines)."""
    mine = [r for r in rows if ablation_kind(r.task)]
    kinds = sorted({k for r in mine if (k := ablation_kind(r.task))})
    lines: list[list[str]] = []
    for kind in kinds:
        lines += _ablation_lines(mine, agents, kind, "all", lambda r: True)
        if kind == "repeat":
            lines += _ablation_lines(mine, agents, kind, "1", lambda r: r.trial == 0)
            lines += _ablation_lines(mine, agents, kind, "2-3", lambda r: r.trial in (1, 2))
    return ["## Ablation tasks", "",
            "Per kind of task (docs/metrics.md, \"Ablation tasks\"); the repeated tasks also "
            "on trial 1 and on trials 2-3, where reuse of experience (`--reuse-experience`) "
            "can act. SR and SPL in percent with their 95 % interval (SR: Wilson score; SPL: "
            "bootstrap), TL in steps.", "",
            *_table(["Kind", "Trials", "Method", "Episodes", "SR", "SPL", "TL (steps)",
                     "Decision calls"], lines), ""]


def suite_sections(rows: Sequence[EpisodeMetrics], agents: Sequence[str]) -> list[str]:
    """The sections the rows' suite has beyond the standard report (none for most)."""
    parts: list[str] = []
    if any(is_protocol_task(r.task) for r in rows):
        parts += protocol_markdown(rows, agents)
    if any(ablation_kind(r.task) for r in rows):
        parts += ablation_markdown(rows, agents)
    return parts
