"""The evaluation's reports: summary.md, summary.csv, summary.tex (the paper's table layouts),
PNG plots and index.html (brainnav.eval.page), all written from per-episode metrics."""

from __future__ import annotations

import csv
import math
from collections.abc import Sequence
from pathlib import Path

from brainnav.eval.agents import ABLATIONS, label
from brainnav.eval.metrics import EpisodeMetrics
from brainnav.eval.page import index_html
from brainnav.eval.plots import plot_hallucination, plot_rates, plot_trajectories
from brainnav.eval.protocol_table import suite_sections
from brainnav.eval.table import Table, intervals, tabulate
from brainnav.tasks import CATEGORIES

SINGLE = ("path", "targeted-search")
COMPLEX = ("multi-step", "avoidance", "multi-target", "interaction")
_NAMES = {"path": "Path Nav", "targeted-search": "Targeted Search Nav",
          "multi-step": "Multi-step", "avoidance": "Avoidance", "multi-target": "Multi-target",
          "interaction": "Interaction"}
_CORE = ("NE", "TL_steps", "SR", "SPL")
CSV_FIELDS = ("agent", "category", "episodes", "NE", "TL_steps", "TL_m", "SR", "OSR", "SPL",
              "nDTW", "SDTW", "BTR", "BSCR", "collisions", "decision_calls", "model_calls",
              "tokens", "cost", "wall_time", "errored")

def _fmt(value: float | None, digits: int = 2) -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "-"
    return f"{value:.{digits}f}"


# ---------------------------------------------------------------------- markdown
def _md_table(header: list[str], lines: list[list[str]]) -> str:
    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    out += ["| " + " | ".join(line) + " |" for line in lines]
    return "\n".join(out)


def _core(cell: dict[str, float]) -> list[str]:
    if not cell.get("episodes"):
        return ["-"] * len(_CORE)
    return [_fmt(cell["NE"]), _fmt(cell["TL_steps"]), _fmt(cell["SR"], 1),
            _fmt(cell["SPL"], 1)]


def _category_table(table: Table, agents: Sequence[str], categories: Sequence[str]) -> str:
    header = ["Method"] + [f"{_NAMES[c]} {k}" for c in categories
                           for k in ("NE↓", "TL↓", "SR↑", "SPL↑")]
    lines = [[label(a)] + [v for c in categories for v in _core(table[(a, c)])]
             for a in agents]
    return _md_table(header, lines)


def _overall_lines(table: Table, agents: Sequence[str]) -> list[list[str]]:
    lines = []
    for agent in agents:
        c = table[(agent, "all")]
        lines.append([label(agent), str(c.get("episodes", 0)), _fmt(c.get("NE")),
                      _fmt(c.get("TL_steps")), _fmt(c.get("TL_m")), _fmt(c.get("SR"), 1),
                      _fmt(c.get("OSR"), 1), _fmt(c.get("SPL"), 1), _fmt(c.get("nDTW"), 1),
                      _fmt(c.get("SDTW"), 1), _fmt(c.get("collisions")),
                      _fmt(c.get("decision_calls"), 1), _fmt(c.get("tokens"), 0),
                      _fmt(c.get("cost"), 4), _fmt(c.get("wall_time")),
                      str(int(c.get("errored", 0)))])
    return lines


_OVERALL = ["Method", "episodes", "NE (m)", "TL (steps)", "TL (m)", "SR", "OSR", "SPL", "nDTW",
            "SDTW", "collisions", "decisions", "tokens", "cost ($)", "loop time (s)", "errored"]


def errored_section(rows: Sequence[EpisodeMetrics]) -> list[str]:
    """The episodes the infrastructure ended (model server, robot link, disk), listed apart:
    they are in no metric, and a resume runs them again."""
    errored = [r for r in rows if r.errored]
    if not errored:
        return []
    lines = [f"- {r.task} / {r.agent} / trial {r.trial}: {r.error}" for r in errored]
    return ["## Errored episodes", "",
            f"{len(errored)} of {len(rows)} episodes errored: the infrastructure failed, not "
            "the agent. They are excluded from every metric above (SR, SPL, ...); run the "
            "same `brainnav eval --out` again to retry them.", "", *lines, ""]


def markdown(table: Table, agents: Sequence[str], title: str, notes: Sequence[str],
             rows: Sequence[EpisodeMetrics] = ()) -> str:
    ablations = [a for a in agents if a == "brainnav" or a in ABLATIONS]
    errored = sum(1 for r in rows if r.errored)
    warning = ([f"- **{errored} errored episodes are excluded from every metric** (see "
                "Errored episodes)"] if errored else [])
    parts = [f"# {title}", "", *[f"- {n}" for n in notes], *warning, "",
             "## Single-command tasks", "", _category_table(table, agents, SINGLE), "",
             "## Complex instruction tasks", "", _category_table(table, agents, COMPLEX), "",
             "## Backtracking", "",
             _md_table(["Method", "BTR", "BSCR"],
                       [[label(a), _fmt(table[(a, "all")].get("BTR"), 1),
                         _fmt(table[(a, "all")].get("BSCR"), 1)] for a in agents]), ""]
    if len(ablations) > 1:
        parts += ["## Ablations (all tasks)", "",
                  _md_table(["Method", "SR", "SPL", "NE (m)", "TL (steps)", "BTR"],
                            [[label(a), _fmt(table[(a, "all")].get("SR"), 1),
                              _fmt(table[(a, "all")].get("SPL"), 1),
                              _fmt(table[(a, "all")].get("NE")),
                              _fmt(table[(a, "all")].get("TL_steps")),
                              _fmt(table[(a, "all")].get("BTR"), 1)] for a in ablations]), ""]
    parts += suite_sections(rows, agents)  # paper-protocol's and ablation's own tables
    parts += ["## All metrics (all tasks)", "", _md_table(_OVERALL, _overall_lines(table,
                                                                                   agents)),
              "", "SR, OSR, SPL, nDTW, SDTW, BTR and BSCR in percent; see docs/metrics.md.", "",
              *errored_section(rows)]
    return "\n".join(parts)


# ------------------------------------------------------------------------- latex
def _tex_escape(text: str) -> str:
    return text.replace("&", r"\&").replace("%", r"\%").replace("_", r"\_")


def _tex_category(table: Table, agents: Sequence[str], categories: Sequence[str],
                  caption: str) -> str:
    cols = "|".join("cccc" for _ in categories)
    head = " & ".join(rf"\multicolumn{{4}}{{c{'|' if i < len(categories) - 1 else ''}}}"
                      rf"{{\textbf{{{_NAMES[c]}}}}}" for i, c in enumerate(categories))
    sub = " & ".join(r"NE $\downarrow$ & TL $\downarrow$ & SR $\uparrow$ & SPL $\uparrow$"
                     for _ in categories)
    body = [rf"{_tex_escape(label(a))} & " + " & ".join(
        v for c in categories for v in _core(table[(a, c)])) + r" \\" for a in agents]
    return "\n".join([r"\begin{table}[htb]", r"\centering", rf"\caption{{{caption}}}",
                      rf"\begin{{tabular}}{{l|{cols}}}", r"\hline",
                      rf"\textbf{{Method}} & {head} \\", r"\hline", rf" & {sub} \\", r"\hline",
                      *body, r"\hline", r"\end{tabular}", r"\end{table}", ""])


def _tex_simple(table: Table, agents: Sequence[str], keys: Sequence[str], caption: str) -> str:
    body = [rf"{_tex_escape(label(a))} & " + " & ".join(
        _fmt(table[(a, "all")].get(k), 1) for k in keys) + r" \\" for a in agents]
    head = " & ".join(rf"\textbf{{{_tex_escape(k)}}}" for k in keys)
    return "\n".join([r"\begin{table}[htb]", r"\centering", rf"\caption{{{caption}}}",
                      rf"\begin{{tabular}}{{l|{'c' * len(keys)}}}", r"\hline",
                      rf"\textbf{{Method}} & {head} \\", r"\hline", *body, r"\hline",
                      r"\end{tabular}", r"\end{table}", ""])


def latex(table: Table, agents: Sequence[str]) -> str:
    ablations = [a for a in agents if a == "brainnav" or a in ABLATIONS]
    parts = [_tex_category(table, agents, SINGLE,
                           "Experimental results under single-command tasks."),
             _tex_category(table, agents, COMPLEX,
                           "Experimental results under complex instruction tasks"),
             _tex_simple(table, agents, ("BTR", "BSCR"), "Backtracking rate and backtracking "
                         "success correction rate comparison")]
    if len(ablations) > 1:
        parts.append(_tex_simple(table, ablations, ("SR", "SPL", "NE", "TL_steps"),
                                 "Ablation study"))
    return "\n".join(parts)


# -------------------------------------------------------------------------- csv
def write_csv(table: Table, agents: Sequence[str], path: Path) -> None:
    with path.open("w", newline="", encoding="utf-8") as handle:
        writer = csv.writer(handle)
        writer.writerow(CSV_FIELDS)
        for agent in agents:
            for category in ("all", *CATEGORIES):
                cell = table[(agent, category)]
                if not cell.get("episodes") and not cell.get("errored"):
                    continue
                writer.writerow([agent, category] + [_csv_value(cell.get(k))
                                                     for k in CSV_FIELDS[2:]])


def _csv_value(value: float | None) -> str:
    if value is None or not math.isfinite(value):
        return ""
    return f"{value:.4f}".rstrip("0").rstrip(".") if isinstance(value, float) else str(value)


# ------------------------------------------------------------------------- index
def write_reports(rows: Sequence[EpisodeMetrics], agents: Sequence[str], out: Path,
                  title: str = "BrainNav evaluation", notes: Sequence[str] = (),
                  plots: bool = True) -> list[Path]:
    """Write every report into ``out``; returns the files written."""
    out.mkdir(parents=True, exist_ok=True)
    table = tabulate(rows, agents)
    spread = intervals(rows, agents)
    (out / "summary.md").write_text(markdown(table, agents, title, notes, rows),
                                    encoding="utf-8")
    (out / "summary.tex").write_text(latex(table, agents), encoding="utf-8")
    write_csv(table, agents, out / "summary.csv")
    rates = sweep = None
    maps: list[Path] = []
    if plots:
        rates = plot_rates(table, agents, out / "sr_spl.png", spread)
        sweep = plot_hallucination(rows, agents, out / "hallucination.png")
        maps = plot_trajectories(rows, agents, out / "trajectories")
    page = index_html(rows, out, table, spread, agents, title, notes, rates, sweep, maps)
    (out / "index.html").write_text(page, encoding="utf-8")
    images = [p for p in (rates, sweep) if p is not None] + maps
    return [out / n for n in ("summary.md", "summary.csv", "summary.tex", "index.html")] + images
