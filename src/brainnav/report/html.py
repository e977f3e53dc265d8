"""A self-contained HTML report of one run: ``report.html`` beside ``episode.jsonl``.

One file with nothing to fetch: the views and the map are inlined as base64 data URLs and the
style sheet is inline, so the report can be mailed or archived on its own. Everything shown
comes from the typed record (:mod:`brainnav.episode`); a killed run (no summary), a replayed step
(no decision) and missing images are all shown as such rather than failing.
"""

from __future__ import annotations

import base64
import json
import math
from enum import Enum
from html import escape
from pathlib import Path
from typing import Any

from brainnav.episode import (
    DecisionRecord,
    Episode,
    EpisodeHeader,
    EpisodeSummary,
    EventRecord,
    MotionRecord,
    ObjectRecord,
    PoseRecord,
    StepRecord,
    ViewRecord,
    read_episode,
)
from brainnav.report.maps import MAP_NAME, draw_episode_map, layout_for
from brainnav.types import Direction

REPORT_NAME = "report.html"
VIEW_ORDER = tuple(d.label for d in Direction)  # front, right, back, left
SUMMARY_FIELDS = ("success", "navigation_error", "steps", "path_length", "stopped",
                  "reused_experience", "decision_calls")
HEADER_FIELDS = ("scene", "robot", "agent", "brain", "perception", "decision", "task", "started_at")
MIME_TYPES = {".jpg": "image/jpeg", ".jpeg": "image/jpeg", ".png": "image/png"}

STYLE = """
body { font-family: system-ui, sans-serif; margin: 1.5em; color: #222; max-width: 1400px; }
h1 { font-size: 1.3em; } h2 { font-size: 1.1em; border-bottom: 1px solid #ccc; }
table.kv td { padding: 0.1em 0.8em 0.1em 0; vertical-align: top; }
table.kv td:first-child { color: #666; }
.views { display: flex; gap: 0.6em; flex-wrap: wrap; }
.view { flex: 1 1 300px; border: 1px solid #ddd; padding: 0.4em; font-size: 0.85em; }
.view img { width: 100%; display: block; }
.missing { background: #eee; color: #888; text-align: center; padding: 3em 0; }
.label { font-weight: bold; text-transform: uppercase; }
.text { white-space: pre-wrap; background: #f7f7f7; padding: 0.4em; font-size: 0.85em; }
.collided { background: #fdd; color: #900; font-weight: bold; }
.event { border-left: 4px solid #e90; background: #fff6e5; padding: 0.3em 0.6em;
         margin: 0.4em 0; }
.event.error { border-color: #c00; background: #fee; }
.notice { background: #fee; border: 1px solid #c00; padding: 0.5em; font-weight: bold; }
.ok { color: #070; font-weight: bold; } .fail { color: #b00; font-weight: bold; }
.replay { background: #eef; padding: 0.3em; }
section.step { margin-bottom: 2em; }
"""


# ----------------------------------------------------------------------------- helpers
def fmt(value: Any, digits: int = 2) -> str:
    """A value as escaped text: numbers rounded, None as a dash, lists joined."""
    if value is None:
        return "&mdash;"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        if math.isinf(value):
            return "&infin;" if value > 0 else "-&infin;"
        return f"{value:.{digits}f}"
    if isinstance(value, Enum):
        return escape(str(value.value))
    if isinstance(value, list | tuple):
        return escape(", ".join(str(getattr(v, "value", v)) for v in value))
    if isinstance(value, dict):
        return escape(json.dumps(value, ensure_ascii=False))
    return escape(str(value))


def key_values(rows: list[tuple[str, str]]) -> str:
    """A two-column table; values must already be HTML (escaped)."""
    body = "".join(f"<tr><td>{escape(k)}</td><td>{v}</td></tr>" for k, v in rows)
    return f'<table class="kv">{body}</table>'


def pose_text(pose: PoseRecord | None) -> str:
    if pose is None:
        return "&mdash;"
    return (f"x {fmt(pose.x)} m, y {fmt(pose.y)} m, "
            f"heading {fmt(pose.heading, 0)}&deg;")


def data_url(run_dir: Path, relative: str | None) -> str | None:
    """An image of the run folder as a data URL; None if it is missing or lies outside."""
    if not relative:
        return None
    root = run_dir.resolve()
    path = (root / relative).resolve()
    if root not in path.parents or not path.is_file():
        return None
    mime = MIME_TYPES.get(path.suffix.lower(), "application/octet-stream")
    return f"data:{mime};base64,{base64.b64encode(path.read_bytes()).decode('ascii')}"


def image_tag(url: str | None, alt: str) -> str:
    if url is None:
        return f'<div class="missing">image missing: {escape(alt)}</div>'
    return f'<img src="{url}" alt="{escape(alt, quote=True)}">'


# ----------------------------------------------------------------------------- header
def header_section(header: EpisodeHeader) -> str:
    rows = [(name, fmt(getattr(header, name))) for name in HEADER_FIELDS]
    instruction = escape(header.instruction or "(no instruction)")
    return (f"<h1>BrainNav episode report</h1><p class=\"text\">{instruction}</p>"
            f"{key_values(rows)}")


def summary_section(summary: EpisodeSummary | None) -> str:
    if summary is None:
        return ('<h2>Summary</h2><p class="notice">The episode did not finish: the log has no '
                "summary (the run was killed or crashed); everything logged is shown below.</p>")
    values = summary.model_dump(exclude={"type"})
    rows = []
    for name in SUMMARY_FIELDS:
        value = values[name]
        text = fmt(value)
        if name == "success" and isinstance(value, bool):
            text = f'<span class="{"ok" if value else "fail"}">{text}</span>'
        rows.append((name.replace("_", " "), text))
    rows += [(k.replace("_", " "), fmt(v)) for k, v in values.items()
             if k not in SUMMARY_FIELDS]
    return f"<h2>Summary</h2>{key_values(rows)}"


def subgoals_section(subgoals: tuple[str, ...]) -> str:
    if not subgoals:
        return "<h2>Subgoals</h2><p>none</p>"
    items = "".join(f"<li>{escape(s)}</li>" for s in subgoals)
    return f"<h2>Subgoals</h2><ol start=\"0\">{items}</ol>"


def map_section(run_dir: Path, episode: Episode) -> str:
    path = run_dir / MAP_NAME
    error = ""
    if not path.is_file():
        try:
            draw_episode_map(episode, path, layout_for(episode))
        except Exception as exc:  # a broken drawing must not cost the rest of the report
            error = f"{type(exc).__name__}: {exc}"
    url = data_url(run_dir, MAP_NAME)
    body = image_tag(url, f"map could not be drawn ({error})" if error else "map")
    return f'<h2>Map</h2><div style="max-width: 900px">{body}</div>'


# ------------------------------------------------------------------------------- views
def objects_list(objects: tuple[ObjectRecord, ...]) -> str:
    if not objects:
        return "<p>no objects</p>"
    items = []
    for obj in objects:
        name = obj.label or " ".join(w for w in (obj.colour, obj.category) if w)
        if obj.name:
            name = f"{name} ({obj.name})"
        items.append(f"<li>{escape(name)}: {fmt(obj.distance)} m, "
                     f"bearing {fmt(obj.bearing, 0)}&deg;</li>")
    return f"<ul>{''.join(items)}</ul>"


def perception_html(view: ViewRecord | None) -> str:
    if view is None:
        return "<p>no perception</p>"
    rows = [("walkable", fmt(view.walkable)),
            ("free distance", f"{fmt(view.free_distance)} m"),
            ("heading", f"{fmt(view.heading, 0)}&deg;")]
    return (f"{key_values(rows)}{objects_list(view.objects)}"
            f'<div class="text">{escape(view.description)}</div>')


def views_html(step: StepRecord, run_dir: Path) -> str:
    perception: dict[str, ViewRecord] = {v.direction.label: v for v in step.perception}
    names = list(VIEW_ORDER) + sorted((set(step.images) | set(perception)) - set(VIEW_ORDER))
    cards = []
    for name in names:
        image = image_tag(data_url(run_dir, step.images.get(name)), f"step {step.step} {name}")
        cards.append(f'<div class="view"><div class="label">{escape(name)}</div>{image}'
                     f"{perception_html(perception.get(name))}</div>")
    return f'<div class="views">{"".join(cards)}</div>'


# ---------------------------------------------------------------------------- decisions
def decision_html(decision: DecisionRecord | None, subgoals: tuple[str, ...],
                  replayed: bool) -> str:
    if decision is None:
        reason = ("replayed from experience: no decision was made" if replayed
                  else "no decision logged")
        return f'<h3>Decision</h3><p class="replay">{reason}</p>'
    index = decision.subgoal_index
    subgoal = subgoals[index] if 0 <= index < len(subgoals) else None
    plan = "".join(f"<li>{escape(item)}</li>" for item in decision.plan)
    rows = [("subgoal", f"{fmt(index)}: {fmt(subgoal)}" if subgoal is not None else fmt(index)),
            ("action", escape(decision.action.describe())),
            ("commands", fmt(decision.commands))]
    return (f'<h3>Decision</h3><div class="text">{escape(decision.thought)}</div>'
            f"<p>Plan:</p><ol>{plan}</ol>{key_values(rows)}")


def motion_html(motion: tuple[MotionRecord, ...]) -> str:
    if not motion:
        return "<h3>Motion</h3><p>no motion</p>"
    rows = []
    for result in motion:
        hit = f"collided with {fmt(result.obstacle)}" if result.collided else "ok"
        rows.append(f'<tr class="{"collided" if result.collided else ""}">'
                    f"<td>{fmt(result.action)}</td><td>{hit}</td>"
                    f"<td>{fmt(result.distance_moved)} m</td>"
                    f"<td>{fmt(result.angle_turned, 0)}&deg;</td>"
                    f"<td>{pose_text(result.pose)}</td>"
                    f"<td>{pose_text(result.true_pose)}</td></tr>")
    head = ("<tr><th>action</th><th>result</th><th>moved</th><th>turned</th>"
            "<th>pose</th><th>true pose</th></tr>")
    return f'<h3>Motion</h3><table class="kv">{head}{"".join(rows)}</table>'


def model_calls_html(step: StepRecord) -> str:
    """What each model was sent and answered at the step."""
    if not step.model_calls:
        return ""
    parts = []
    for call in step.model_calls:
        images = ", ".join(f"{i.label} {i.width}x{i.height} ({i.bytes} B)" for i in call.images)
        rows = [("model", escape(f"{call.model} ({call.source})")),
                ("requests / replies", f"{call.requests} / {call.replies}"),
                ("tokens", f"{call.prompt_tokens} + {call.completion_tokens}"),
                ("latency", f"{fmt(call.latency_s)} s"), ("cost", fmt(call.cost_usd, 5)),
                ("images", escape(images) or "none"), ("error", fmt(call.error))]
        parts.append(f"<details><summary>{escape(call.purpose)}</summary>{key_values(rows)}"
                     f'<p>Prompt:</p><div class="text">{escape(call.prompt)}</div>'
                     f'<p>Reply:</p><div class="text">{escape(call.raw_reply)}</div>'
                     "</details>")
    return f"<h3>Model calls</h3>{''.join(parts)}"


def event_html(event: EventRecord) -> str:
    css = "event error" if "error" in event.kind.lower() else "event"
    return (f'<div class="{css}"><b>{escape(event.kind)}</b> (step {fmt(event.step)}): '
            f"{escape(event.message)}</div>")


# -------------------------------------------------------------------------------- steps
def step_section(step: StepRecord, events: list[EventRecord], run_dir: Path,
                 subgoals: tuple[str, ...]) -> str:
    rows = [("place", fmt(step.place)), ("time", f"{fmt(step.time, 1)} s"),
            ("pose (odometry)", pose_text(step.pose)),
            ("true pose", pose_text(step.true_pose)),
            ("reused experience", fmt(step.reused_experience)),
            ("model calls", fmt(len(step.model_calls)))]
    recall = escape(step.recall)
    return (f'<section class="step"><h2>Step {fmt(step.step)}</h2>{key_values(rows)}'
            f"{views_html(step, run_dir)}"
            f'<h3>Recall</h3><div class="text">{recall or "(nothing recalled)"}</div>'
            f"{decision_html(step.decision, subgoals, step.reused_experience)}"
            f"{motion_html(step.motion)}{model_calls_html(step)}"
            f"{''.join(event_html(e) for e in events)}</section>")


def body_sections(episode: Episode, run_dir: Path) -> str:
    """Steps in log order; an event goes with its step's section, else where it was logged."""
    step_numbers = {s.step for s in episode.steps}
    by_step: dict[int, list[EventRecord]] = {}
    for event in episode.events:
        if event.step in step_numbers:
            by_step.setdefault(event.step, []).append(event)
    parts = []
    for entry in episode.entries:
        if isinstance(entry, StepRecord):
            parts.append(step_section(entry, by_step.pop(entry.step, []), run_dir,
                                      episode.header.subgoals))
        elif entry.step not in step_numbers:
            parts.append(event_html(entry))
    return "".join(parts)


def render_report(episode: Episode, run_dir: Path) -> str:
    header = episode.header
    title = escape((header.instruction or "episode")[:120])
    truncated = ('<p class="notice">The last line of the log was torn (the process died '
                 "while writing it) and is left out.</p>" if episode.truncated else "")
    return ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
            f"<title>BrainNav: {title}</title><style>{STYLE}</style></head><body>"
            f"{header_section(header)}{truncated}{summary_section(episode.summary)}"
            f"{subgoals_section(header.subgoals)}{map_section(run_dir, episode)}"
            f"{body_sections(episode, run_dir)}</body></html>\n")


def write_report(run_dir: Path) -> Path:
    """Write ``run_dir/report.html`` from the run's log and images; returns its path."""
    run_dir = Path(run_dir)
    path = run_dir / REPORT_NAME
    path.write_text(render_report(read_episode(run_dir), run_dir), encoding="utf-8")
    return path
