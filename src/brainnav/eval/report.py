"""The evaluation's reports: summary.md, summary.csv, summary.tex (the paper's table layouts),
PNG plots and index.html (brainnav.eval.index_page), all written from per-episode metrics, each
whole or not at all (a temporary file, then a rename: brainnav.eval.integrity)."""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Sequence
from pathlib import Path

from brainnav.episode.failure import FAILURES
from brainnav.errors import RecordWriteError
from brainnav.eval.agents import ABLATIONS, label
from brainnav.eval.episode_scores import TRACEBACK_FILE
from brainnav.eval.index_page import Levels, index_html
from brainnav.eval.metrics import EpisodeMetrics
from brainnav.eval.paired import (
    Difference,
    baseline_differences,
    compared_agents,
    compared_baselines,
    differences,
    flagged,
    identical,
)
from brainnav.eval.plots import plot_hallucination, plot_rates, plot_trajectories
from brainnav.eval.protocol_table import suite_sections
from brainnav.eval.table import (
    Intervals,
    Table,
    by_level,
    episodes_text,
    failures,
    intervals,
    tabulate,
    with_interval,
)
from brainnav.eval.table import fmt as _fmt
from brainnav.tasks.task import CATEGORIES, CATEGORY_NAMES, LANGUAGE_CATEGORIES
from brainnav.userfiles import write_atomic

SINGLE = ("path", "targeted-search")
COMPLEX = ("multi-step", "avoidance", "multi-target", "interaction")
_NAMES = {**CATEGORY_NAMES, "all": "All tasks"}
_CORE = ("NE", "TL_steps", "SR", "SPL")
#: Figures of other conventions, shown where the aggregate has them (other branches' fields).
OPTIONAL_COLUMNS = (("SR_3m", "SR 3 m (<)"), ("OSR_3m", "OSR 3 m (<)"),
                    ("SPL_geodesic", "SPL geodesic"), ("nDTW_3m", "nDTW 3 m"),
                    ("SDTW_3m", "SDTW 3 m"))
CSV_FIELDS = ("agent", "category", "hallucination", "episodes", "NE", "TL_steps", "TL_m", "SR",
              "SR_low", "SR_high", "SR_bootstrap_low", "SR_bootstrap_high", "OSR", "SPL",
              "SPL_low", "SPL_high", "nDTW", "SDTW", "BTR",
              "BSCR", "collisions", "decision_calls", "model_calls", "tokens", "cost",
              "wall_time", "refused", "errored_agent", "errored")


def optional_keys(table: Table) -> list[tuple[str, str]]:
    """The optional figures some cell of ``table`` has."""
    return [(k, h) for k, h in OPTIONAL_COLUMNS
            if any(math.isfinite(c.get(k, math.nan)) for c in table.values())]


# ---------------------------------------------------------------------- markdown
def _md_table(header: list[str], lines: list[list[str]]) -> str:
    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    out += ["| " + " | ".join(line) + " |" for line in lines]
    return "\n".join(out)


def _core(cell: dict[str, float], spread: dict[str, tuple[float, float]] | None = None
          ) -> list[str]:
    if not cell.get("episodes"):
        return ["-"] * (len(_CORE) + 1)
    spread = spread or {}
    return [episodes_text(cell), _fmt(cell["NE"]), _fmt(cell["TL_steps"]),
            with_interval(cell["SR"], spread.get("SR")),
            with_interval(cell["SPL"], spread.get("SPL"))]


def _category_table(table: Table, agents: Sequence[str], categories: Sequence[str],
                    spread: Intervals | None = None) -> str:
    categories = [c for c in categories if any(table[(a, c)].get("episodes") for a in agents)]
    if not categories:
        return "No episodes of these categories in this evaluation."
    header = ["Method"] + [f"{_NAMES[c]} {k}" for c in categories
                           for k in ("n", "NE↓", "TL (steps)↓", "SR↑", "SPL↑")]
    lines = [[label(a)] + [v for c in categories
                           for v in _core(table[(a, c)], (spread or {}).get((a, c)))]
             for a in agents]
    return _md_table(header, lines)


def _overall_lines(table: Table, agents: Sequence[str], spread: Intervals | None = None,
                   extra: Sequence[tuple[str, str]] = ()) -> list[list[str]]:
    lines = []
    for agent in agents:
        c = table[(agent, "all")]
        s = (spread or {}).get((agent, "all"), {})
        lines.append([label(agent), str(c.get("episodes", 0)), _fmt(c.get("NE")),
                      _fmt(c.get("TL_steps")), _fmt(c.get("TL_m")),
                      with_interval(c.get("SR"), s.get("SR")),
                      _bounds(s.get("SR_bootstrap")), _fmt(c.get("OSR"), 1),
                      with_interval(c.get("SPL"), s.get("SPL")), _fmt(c.get("nDTW"), 1),
                      _fmt(c.get("SDTW"), 1),
                      *(with_interval(c.get(k), s.get(k)) for k, _ in extra),
                      _fmt(c.get("collisions")),
                      _fmt(c.get("decision_calls"), 1), _fmt(c.get("tokens"), 0),
                      _fmt(c.get("cost"), 4), _fmt(c.get("wall_time")),
                      str(int(c.get("refused", 0))), str(int(c.get("errored", 0)))])
    return lines


_OVERALL = ["Method", "episodes", "NE (m)", "TL (steps)", "TL (m)", "SR", "SR bootstrap", "OSR",
            "SPL", "nDTW", "SDTW", "collisions", "decisions", "tokens", "cost ($)",
            "loop time (s)", "refused", "errored"]
#: The optional figures go in after SDTW.
_BEFORE_OPTIONAL = _OVERALL.index("SDTW") + 1


def errored_section(rows: Sequence[EpisodeMetrics]) -> list[str]:
    """The episodes an exception ended, listed apart with what ended them and where their
    tracebacks are: the infrastructure's (model server, robot link, disk) are in no metric
    and a resume runs them again; BrainNav's own code's count as failures."""
    errored = [r for r in rows if r.errored]
    if not errored:
        return []
    apart = [r for r in errored if not r.counted]
    lines = [f"{len(errored)} of {len(rows)} episodes errored."]
    if apart:
        lines.append(f"{len(apart)} the infrastructure ended (the model server, the robot "
                     "link or the disk failed, not the agent): they are excluded from every "
                     "metric above (SR, SPL, ...); run the same `brainnav eval --out` again "
                     "to retry them.")
    if len(apart) < len(errored):
        lines.append(f"{len(errored) - len(apart)} ended on an exception in BrainNav's own "
                     "code: they count as failures in every metric above, and the same "
                     "command does not run them again.")
    listed = [f"- {r.task} / {r.agent} / h{r.hallucination:g} / trial {r.trial} "
              f"({r.error_kind or 'infrastructure'}): {r.error or r.reason}; traceback: "
              f"{Path(r.run_dir) / TRACEBACK_FILE}" for r in errored]
    return ["## Errored episodes", "", " ".join(lines), "", *listed, ""]


def refused_section(rows: Sequence[EpisodeMetrics]) -> list[str]:
    """The instructions the agent refused, with its words: failures in every metric."""
    refused = [r for r in rows if r.failure == "refused"]
    if not refused:
        return []
    listed = [f"- {r.task} / {r.agent} / h{r.hallucination:g} / trial {r.trial}: "
              f"{r.refusal or r.reason}" for r in refused]
    return ["## Refused instructions", "",
            f"{len(refused)} of {len(rows)} episodes: the agent refused the instruction "
            "before it moved (counted as failures).", "", *listed, ""]


def failure_section(rows: Sequence[EpisodeMetrics], agents: Sequence[str]) -> list[str]:
    """How the episodes of each agent and category ended: successes and each failure
    (docs/metrics.md, "Why an episode failed")."""
    counts = failures(rows, agents)
    shown = ["success", *(f for f in FAILURES if any(c[f] for c in counts.values())),
             *sorted({f for c in counts.values() for f in c} - {"success", *FAILURES})]
    lines = [[label(agent), _NAMES[category]] + [str(c[f]) if c[f] else "-" for f in shown]
             for agent in agents for category in ("all", *CATEGORIES)
             if sum((c := counts[(agent, category)]).values())]
    if not lines:
        return []
    return ["## Why episodes failed", "",
            "Episodes per agent and category by how they ended (docs/metrics.md, \"Why an "
            "episode failed\"): decided from each episode's log; `failure` in its "
            "metrics.json.", "", _md_table(["Method", "Category", *shown], lines), ""]


def _bounds(interval: tuple[float, float] | None) -> str:
    return "-" if interval is None else f"[{_fmt(interval[0], 0)}, {_fmt(interval[1], 0)}]"


def _difference(found: Difference | None) -> str:
    if found is None:
        return "-"
    test = "" if found.test is None else f", p={found.test.p_value:.2g}"
    text = f"{with_interval(found.mean, found.interval)} (n={found.pairs}{test})"
    return f"**{text}**" if found.significant else text


#: How the paired tables' differences are read (after what each Δ subtracts).
_PAIRED_NOTE = ("in points, over episodes of the same task and trial (the same start, people "
                "and noise draw), with a paired-bootstrap 95 % interval; n: matched pairs; p "
                "(SR): McNemar's exact test on the pairs where one agent succeeded and the "
                "other failed. Bold: the interval excludes 0 and, for SR, p < 0.05.")


def ablation_section(rows: Sequence[EpisodeMetrics], agents: Sequence[str],
                     same: dict[str, tuple[int, int]] | None = None) -> list[str]:
    """Each ablation minus BrainNav over matched (task, trial) episodes, per category, with
    paired-bootstrap 95 % intervals; and which ablations never changed a trajectory."""
    ablations = compared_agents(agents)
    if not ablations:
        return []
    found = {(d.agent, d.category, d.metric): d for d in differences(rows, agents)}
    shown = [c for c in ("all", *CATEGORIES) if any((a, c, "SR") in found for a in ablations)]
    same = same if same is not None else identical(rows, agents)
    header = ["Ablation", "identical trajectories"] + [f"{_NAMES[c]} Δ{k}" for c in shown
                                                      for k in ("SR", "SPL")]
    lines = []
    for agent in ablations:
        count, pairs = same.get(agent, (0, 0))
        mark = f"{count}/{pairs}" + (" **all identical**" if agent in flagged(same) else "")
        lines.append([label(agent), mark] + [_difference(found.get((agent, c, k)))
                                             for c in shown for k in ("SR", "SPL")])
    out = ["## Ablations against BrainNav (paired)", "",
           f"Δ: the ablation minus BrainNav {_PAIRED_NOTE}", "", _md_table(header, lines), ""]
    for agent in flagged(same):
        out += [f"- **{label(agent)} is trajectory-identical to BrainNav on every episode** "
                f"({same[agent][1]} of {same[agent][1]}): the tasks never exercised what it "
                "removes; its row is no evidence about that module.", ""]
    return out


def baseline_section(rows: Sequence[EpisodeMetrics], agents: Sequence[str]) -> list[str]:
    """BrainNav minus each baseline over matched (task, trial) episodes, per category, with
    paired-bootstrap 95 % intervals and McNemar's test for SR."""
    baselines = compared_baselines(agents)
    if not baselines:
        return []
    found = {(d.agent, d.category, d.metric): d for d in baseline_differences(rows, agents)}
    shown = [c for c in ("all", *CATEGORIES) if any((a, c, "SR") in found for a in baselines)]
    header = ["BrainNav minus"] + [f"{_NAMES[c]} Δ{k}" for c in shown for k in ("SR", "SPL")]
    lines = [[label(agent)] + [_difference(found.get((agent, c, k)))
                               for c in shown for k in ("SR", "SPL")] for agent in baselines]
    return ["## BrainNav against the baselines (paired)", "",
            f"Δ: BrainNav minus the baseline {_PAIRED_NOTE}", "", _md_table(header, lines), ""]


def _language_block(table: Table, agents: Sequence[str], spread: Intervals | None,
                    depth: str) -> list[str]:
    """Relation, negation and return (the ``language`` suite), where there are episodes of
    them: measured beside targeted search, which the single-command table shows."""
    if not any(table[(a, c)].get("episodes") for a in agents for c in LANGUAGE_CATEGORIES):
        return []
    return [f"{depth} Language tasks", "",
            _category_table(table, agents, LANGUAGE_CATEGORIES, spread), ""]


def _level_body(table: Table, spread: Intervals, agents: Sequence[str],
                rows: Sequence[EpisodeMetrics], depth: str = "##",
                same: dict[str, tuple[int, int]] | None = None) -> list[str]:
    extra = optional_keys(table)
    body = [f"{depth} Single-command tasks", "", _category_table(table, agents, SINGLE, spread),
            "", f"{depth} Complex instruction tasks", "",
            _category_table(table, agents, COMPLEX, spread), "",
            *_language_block(table, agents, spread, depth),
            f"{depth} Backtracking", "",
            _md_table(["Method", "BTR", "BSCR"],
                      [[label(a), _fmt(table[(a, "all")].get("BTR"), 1),
                        _fmt(table[(a, "all")].get("BSCR"), 1)] for a in agents]), ""]
    body += [line.replace("## ", f"{depth} ", 1) if line.startswith("## ") else line
             for line in [*baseline_section(rows, agents),
                          *ablation_section(rows, agents, same),
                          *suite_sections(rows, agents)]]  # paper-protocol's, ablation's
    body += [f"{depth} All metrics (all tasks)", "",
             _md_table(_OVERALL[:_BEFORE_OPTIONAL] + [h for _, h in extra]
                       + _OVERALL[_BEFORE_OPTIONAL:],
                       _overall_lines(table, agents, spread, extra)), ""]
    return body


def markdown(table: Table, agents: Sequence[str], title: str, notes: Sequence[str],
             rows: Sequence[EpisodeMetrics] = (), spread: Intervals | None = None,
             levels: Levels | None = None) -> str:
    """summary.md: the tables of each hallucination level (one level: no level headings),
    every SR and SPL with its 95 % interval and every cell with its episode count."""
    apart = sum(1 for r in rows if r.errored and not r.counted)
    crashed = sum(1 for r in rows if r.errored and r.counted)
    warning = ([f"- **{apart} errored episodes are excluded from every metric** (the "
                "infrastructure failed; see Errored episodes)"] if apart else [])
    warning += ([f"- **{crashed} episodes ended on an exception in BrainNav's own code** "
                 "(counted as failures; see Errored episodes)"] if crashed else [])
    counts = sorted({int(c.get("episodes", 0)) for c in table.values() if c.get("episodes")})
    cells = [f"- episodes per cell (agent x category): {', '.join(map(str, counts))}; "
             "[a, b]: 95 % interval over the cell's episodes, for SR the Wilson score "
             "interval (honest at a few episodes; SR's bootstrap is in All metrics and "
             "summary.csv), for the others a bootstrap"] if counts else []
    parts = [f"# {title}", "", *[f"- {n}" for n in notes], *cells, *warning, ""]
    if levels is None or len(levels) < 2:
        parts += _level_body(table, spread or {}, agents, rows)
    else:
        parts += ["Hallucination sweep: the tables of each level below; "
                  "hallucination.png draws SR and SPL against the level.", ""]
        for level, (at, spread_at, rows_at) in levels.items():
            parts += [f"## Hallucination {level:g}", "",
                      *_level_body(at, spread_at, agents, rows_at, "###")]
    parts += ["SR, OSR, SPL, nDTW, SDTW, BTR and BSCR in percent; see docs/metrics.md. "
              "SR, OSR: within the task's radius (1 m), inclusive, as the paper; the 3 m columns: "
              "strictly below 3 m, as R2R and VLN-CE (nDTW's d_th 1 m and 3 m).", "",
              *failure_section(rows, agents), *errored_section(rows), *refused_section(rows)]
    return "\n".join(parts)


# ------------------------------------------------------------------------- latex
def _tex_escape(text: str) -> str:
    return text.replace("&", r"\&").replace("%", r"\%").replace("_", r"\_")


def _tex_core(cell: dict[str, float], spread: dict[str, tuple[float, float]]) -> list[str]:
    values = _core(cell, spread)[1:]
    return [v.replace(" [", r" {\scriptsize [") + "}" if "[" in v else v
            for v in values]


def _tex_category(table: Table, agents: Sequence[str], categories: Sequence[str],
                  caption: str, spread: Intervals | None = None) -> str:
    cols = "|".join("cccc" for _ in categories)
    head = " & ".join(rf"\multicolumn{{4}}{{c{'|' if i < len(categories) - 1 else ''}}}"
                      rf"{{\textbf{{{_NAMES[c]}}}}}" for i, c in enumerate(categories))
    sub = " & ".join(r"NE $\downarrow$ & TL $\downarrow$ & SR $\uparrow$ & SPL $\uparrow$"
                     for _ in categories)
    body = [rf"{_tex_escape(label(a))} & " + " & ".join(
        v for c in categories for v in _tex_core(table[(a, c)], (spread or {}).get((a, c), {})))
        + r" \\" for a in agents]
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


def latex(table: Table, agents: Sequence[str], spread: Intervals | None = None,
          level: str = "") -> str:
    """The paper's tables; SR and SPL with their 95 % intervals in small type."""
    ablations = [a for a in agents if a == "brainnav" or a in ABLATIONS]
    parts = [_tex_category(table, agents, SINGLE,
                           f"Experimental results under single-command tasks{level}.", spread),
             _tex_category(table, agents, COMPLEX,
                           f"Experimental results under complex instruction tasks{level}",
                           spread),
             _tex_simple(table, agents, ("BTR", "BSCR"), "Backtracking rate and backtracking "
                         f"success correction rate comparison{level}")]
    if len(ablations) > 1:
        parts.append(_tex_simple(table, ablations, ("SR", "SPL", "NE", "TL_steps"),
                                 f"Ablation study{level}"))
    return "\n".join(parts)


# -------------------------------------------------------------------------- csv
def csv_text(table: Table, agents: Sequence[str], spread: Intervals | None = None,
             levels: Levels | None = None) -> str:
    """summary.csv: a row per (agent, category, level) with SR's and SPL's 95 % bounds, the
    optional figures (SR_3m, SPL_geodesic, nDTW_3m) when some cell has them, and the cell's
    refused and errored episodes (``errored_agent`` of them in ``episodes``)."""
    if levels is None:
        levels = {math.nan: (table, spread or {}, [])}
    extra = [k for k, _ in optional_keys({key: c for at, _, _ in levels.values()
                                          for key, c in at.items()})]
    counts = CSV_FIELDS.index("refused")
    fields = [*CSV_FIELDS[:counts], *extra, *CSV_FIELDS[counts:]]
    handle = io.StringIO()
    writer = csv.writer(handle)
    writer.writerow(fields)
    for level, (at, spread_at, _) in levels.items():
        for agent in agents:
            for category in ("all", *CATEGORIES):
                cell = dict(at[(agent, category)])
                if not cell.get("episodes") and not cell.get("errored"):
                    continue
                cell["hallucination"] = level
                for key, bounds in spread_at.get((agent, category), {}).items():
                    cell[f"{key}_low"], cell[f"{key}_high"] = bounds
                writer.writerow([agent, category] + [_csv_value(cell.get(k))
                                                     for k in fields[2:]])
    return handle.getvalue()


def write_csv(table: Table, agents: Sequence[str], path: Path,
              spread: Intervals | None = None, levels: Levels | None = None) -> None:
    """summary.csv (:func:`csv_text`), written whole or not at all."""
    write_atomic(path, csv_text(table, agents, spread, levels))


def _csv_value(value: float | None) -> str:
    if value is None or not math.isfinite(value):
        return ""
    return f"{value:.4f}".rstrip("0").rstrip(".") if isinstance(value, float) else str(value)


# ------------------------------------------------------------------------- index
def per_level(rows: Sequence[EpisodeMetrics], agents: Sequence[str]) -> Levels:
    """Each hallucination level's table, intervals and rows."""
    return {level: (tabulate(at, agents), intervals(at, agents), at)
            for level, at in by_level(rows).items()}


def write_reports(rows: Sequence[EpisodeMetrics], agents: Sequence[str], out: Path,
                  title: str = "BrainNav evaluation", notes: Sequence[str] = (),
                  plots: bool = True) -> list[Path]:
    """Write every report into ``out``; returns the files written. A sweep's tables are
    per level; the per-category bars are drawn at the lowest level. Each file is written
    whole or not at all; a disk that fails (full, read-only) raises RecordWriteError (one
    line, exit 2) naming the file, and what was written before stays whole."""
    try:
        return _write_reports(rows, agents, out, title, notes, plots)
    except OSError as error:
        raise RecordWriteError(
            f"cannot write the evaluation's reports in {out}: {error.strerror or error}; no "
            f"report was left half written and the episodes' results are kept: free space "
            "(or make the folder writable) and run the same command again") from error


def _write_reports(rows: Sequence[EpisodeMetrics], agents: Sequence[str], out: Path,
                   title: str, notes: Sequence[str], plots: bool) -> list[Path]:
    out.mkdir(parents=True, exist_ok=True)
    levels = per_level(rows, agents)
    first = next(iter(levels.values()), None)
    table, spread, _ = first if first else (tabulate(rows, agents), intervals(rows, agents), [])
    write_atomic(out / "summary.md", markdown(table, agents, title, notes, rows, spread,
                                              levels))
    sweep_tex = len(levels) > 1
    write_atomic(out / "summary.tex", "\n".join(
        latex(at, agents, spread_at, f" (hallucination {level:g})" if sweep_tex else "")
        for level, (at, spread_at, _) in (levels or {0.0: (table, spread, [])}).items()))
    write_csv(table, agents, out / "summary.csv", spread, levels or None)
    rates = sweep = None
    maps: list[Path] = []
    if plots:
        rates = plot_rates(table, agents, out / "sr_spl.png", spread)
        sweep = plot_hallucination(rows, agents, out / "hallucination.png")
        maps = plot_trajectories(rows, agents, out / "trajectories")
    same = identical(rows, agents)
    page = index_html(rows, out, table, spread, agents, title, notes, rates, sweep, maps,
                      levels=levels, same=same)
    write_atomic(out / "index.html", page)
    images = [p for p in (rates, sweep) if p is not None] + maps
    return [out / n for n in ("summary.md", "summary.csv", "summary.tex", "index.html")] + images
