"""A self-contained HTML report of one run: ``report.html`` beside ``episode.jsonl``.

One file with nothing to fetch: the views and the map are inlined as base64 data URLs and the
style sheet is inline, so the report can be mailed or archived on its own. Everything shown
comes from the log (see :mod:`brainnav.report.log`); a killed run (no summary), a replayed step
(no decision) and missing images are all shown as such rather than failing.
"""

from __future__ import annotations

import base64
import json
from html import escape
from pathlib import Path
from typing import Any

from brainnav.report.log import read_log
from brainnav.report.maps import MAP_NAME, draw_episode_map, header_of, layout_for
from brainnav.types import Direction

REPORT_NAME = "report.html"
VIEW_ORDER = tuple(d.label for d in Direction)  # front, right, back, left
SUMMARY_FIELDS = ("success", "navigation_error", "steps", "path_length", "stopped",
                  "reused_experience", "decision_calls")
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
    """A logged value as escaped text: numbers rounded, None as a dash, lists joined."""
    if value is None:
        return "&mdash;"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        return f"{value:.{digits}f}"
    if value in ("inf", "-inf"):
        return "&infin;" if value == "inf" else "-&infin;"
    if isinstance(value, list | tuple):
        return escape(", ".join(str(v) for v in value))
    if isinstance(value, dict):
        return escape(json.dumps(value, ensure_ascii=False))
    return escape(str(value))


def key_values(rows: list[tuple[str, str]]) -> str:
    """A two-column table; values must already be HTML (escaped)."""
    body = "".join(f"<tr><td>{escape(k)}</td><td>{v}</td></tr>" for k, v in rows)
    return f'<table class="kv">{body}</table>'


def pose_text(pose: Any) -> str:
    if not isinstance(pose, dict):
        return "&mdash;"
    return (f"x {fmt(pose.get('x'))} m, y {fmt(pose.get('y'))} m, "
            f"heading {fmt(pose.get('heading'), 0)}&deg;")


def view_name(value: Any) -> str:
    """Direction as logged (a name, or the IntEnum's number) as the view's name."""
    text = str(value).strip().lower()
    if text.isdigit() and int(text) < len(VIEW_ORDER):
        return VIEW_ORDER[int(text)]
    return text.removeprefix("direction.")


def data_url(run_dir: Path, relative: Any) -> str | None:
    """An image of the run folder as a data URL; None if it is missing or lies outside."""
    if not isinstance(relative, str) or not relative:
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
def header_section(header: dict[str, Any]) -> str:
    rows = [(name, fmt(header.get(name))) for name in
            ("scene", "robot", "brain", "task", "id", "started_at")]
    instruction = escape(str(header.get("instruction") or "(no instruction)"))
    return (f"<h1>BrainNav episode report</h1><p class=\"text\">{instruction}</p>"
            f"{key_values(rows)}")


def summary_section(summary: dict[str, Any] | None) -> str:
    if summary is None:
        return ('<h2>Summary</h2><p class="notice">The episode did not finish: the log has no '
                "summary (the run was killed or crashed); everything logged is shown below.</p>")
    rows = []
    for name in SUMMARY_FIELDS:
        value = summary.get(name)
        text = fmt(value)
        if name == "success" and isinstance(value, bool):
            text = f'<span class="{"ok" if value else "fail"}">{text}</span>'
        rows.append((name.replace("_", " "), text))
    rows += [(k.replace("_", " "), fmt(v)) for k, v in summary.items()
             if k not in SUMMARY_FIELDS and k != "type"]
    return f"<h2>Summary</h2>{key_values(rows)}"


def subgoals_section(subgoals: list[Any]) -> str:
    if not subgoals:
        return "<h2>Subgoals</h2><p>none</p>"
    items = "".join(f"<li>{escape(str(s))}</li>" for s in subgoals)
    return f"<h2>Subgoals</h2><ol start=\"0\">{items}</ol>"


def map_section(run_dir: Path, records: list[dict[str, Any]]) -> str:
    path = run_dir / MAP_NAME
    error = ""
    if not path.is_file():
        try:
            draw_episode_map(records, path, layout_for(records))
        except Exception as exc:  # a broken drawing must not cost the rest of the report
            error = f"{type(exc).__name__}: {exc}"
    url = data_url(run_dir, MAP_NAME)
    body = image_tag(url, f"map could not be drawn ({error})" if error else "map")
    return f'<h2>Map</h2><div style="max-width: 900px">{body}</div>'


# ------------------------------------------------------------------------------- views
def objects_list(objects: list[Any]) -> str:
    if not objects:
        return "<p>no objects</p>"
    items = []
    for obj in objects:
        if not isinstance(obj, dict):
            continue
        name = obj.get("label") or " ".join(
            str(obj[k]) for k in ("colour", "category") if obj.get(k))
        if obj.get("name"):
            name = f"{name} ({obj['name']})"
        items.append(f"<li>{escape(str(name))}: {fmt(obj.get('distance'))} m, "
                     f"bearing {fmt(obj.get('bearing'), 0)}&deg;</li>")
    return f"<ul>{''.join(items)}</ul>"


def perception_html(view: dict[str, Any] | None) -> str:
    if view is None:
        return "<p>no perception</p>"
    rows = [("walkable", fmt(view.get("walkable"))),
            ("free distance", f"{fmt(view.get('free_distance'))} m"),
            ("heading", f"{fmt(view.get('heading'), 0)}&deg;")]
    description = escape(str(view.get("description") or ""))
    return (f"{key_values(rows)}{objects_list(view.get('objects') or [])}"
            f'<div class="text">{description}</div>')


def views_html(step: dict[str, Any], run_dir: Path) -> str:
    images = {view_name(k): v for k, v in (step.get("images") or {}).items()}
    perception = {view_name(v.get("direction")): v for v in step.get("perception") or []
                  if isinstance(v, dict)}
    names = list(VIEW_ORDER) + sorted((set(images) | set(perception)) - set(VIEW_ORDER))
    cards = []
    for name in names:
        image = image_tag(data_url(run_dir, images.get(name)), f"step {step.get('step')} {name}")
        cards.append(f'<div class="view"><div class="label">{escape(name)}</div>{image}'
                     f"{perception_html(perception.get(name))}</div>")
    return f'<div class="views">{"".join(cards)}</div>'


# ---------------------------------------------------------------------------- decisions
def action_text(action: Any) -> str:
    if not isinstance(action, dict):
        return fmt(action)
    text = fmt(action.get("kind"))
    if action.get("place") is not None:
        text += f" to place {fmt(action['place'])}"
    if action.get("path"):
        text += f" via {fmt(action['path'])}"
    return text


def decision_html(decision: Any, subgoals: list[Any], replayed: bool) -> str:
    if not isinstance(decision, dict):
        reason = ("replayed from experience: no decision was made" if replayed
                  else "no decision logged")
        return f'<h3>Decision</h3><p class="replay">{reason}</p>'
    index = decision.get("subgoal_index")
    subgoal = (subgoals[index] if isinstance(index, int) and 0 <= index < len(subgoals)
               else None)
    plan = "".join(f"<li>{escape(str(item))}</li>" for item in decision.get("plan") or [])
    rows = [("subgoal", f"{fmt(index)}: {fmt(subgoal)}" if subgoal is not None else fmt(index)),
            ("action", action_text(decision.get("action"))),
            ("commands", fmt(decision.get("commands") or []))]
    thought = escape(str(decision.get("thought") or ""))
    return (f'<h3>Decision</h3><div class="text">{thought}</div>'
            f"<p>Plan:</p><ol>{plan}</ol>{key_values(rows)}")


def motion_html(motion: list[Any]) -> str:
    if not motion:
        return "<h3>Motion</h3><p>no motion</p>"
    rows = []
    for result in motion:
        if not isinstance(result, dict):
            continue
        collided = bool(result.get("collided"))
        hit = f"collided with {fmt(result.get('obstacle'))}" if collided else "ok"
        rows.append(f'<tr class="{"collided" if collided else ""}">'
                    f"<td>{fmt(result.get('action'))}</td><td>{hit}</td>"
                    f"<td>{fmt(result.get('distance_moved'))} m</td>"
                    f"<td>{fmt(result.get('angle_turned'), 0)}&deg;</td>"
                    f"<td>{pose_text(result.get('pose'))}</td>"
                    f"<td>{pose_text(result.get('true_pose'))}</td></tr>")
    head = ("<tr><th>action</th><th>result</th><th>moved</th><th>turned</th>"
            "<th>pose</th><th>true pose</th></tr>")
    return f'<h3>Motion</h3><table class="kv">{head}{"".join(rows)}</table>'


def event_html(event: dict[str, Any]) -> str:
    kind = str(event.get("kind") or "event")
    css = "event error" if "error" in kind.lower() else "event"
    return (f'<div class="{css}"><b>{escape(kind)}</b> (step {fmt(event.get("step"))}): '
            f"{escape(str(event.get('message') or ''))}</div>")


# -------------------------------------------------------------------------------- steps
def step_section(step: dict[str, Any], events: list[dict[str, Any]], run_dir: Path,
                 subgoals: list[Any]) -> str:
    replayed = bool(step.get("reused_experience"))
    rows = [("place", fmt(step.get("place"))), ("time", f"{fmt(step.get('time'), 1)} s"),
            ("pose (odometry)", pose_text(step.get("pose"))),
            ("true pose", pose_text(step.get("true_pose"))),
            ("reused experience", fmt(replayed)),
            ("model calls", fmt(len(step.get("model_calls") or [])))]
    recall = escape(str(step.get("recall") or ""))
    return (f'<section class="step"><h2>Step {fmt(step.get("step"))}</h2>{key_values(rows)}'
            f"{views_html(step, run_dir)}"
            f'<h3>Recall</h3><div class="text">{recall or "(nothing recalled)"}</div>'
            f"{decision_html(step.get('decision'), subgoals, replayed)}"
            f"{motion_html(step.get('motion') or [])}"
            f"{''.join(event_html(e) for e in events)}</section>")


def body_sections(records: list[dict[str, Any]], run_dir: Path, subgoals: list[Any]) -> str:
    """Steps in log order; an event goes with its step's section, else where it was logged."""
    step_numbers = {r.get("step") for r in records if r.get("type") == "step"}
    by_step: dict[Any, list[dict[str, Any]]] = {}
    for record in records:
        if record.get("type") == "event" and record.get("step") in step_numbers:
            by_step.setdefault(record.get("step"), []).append(record)
    parts = []
    for record in records:
        if record.get("type") == "step":
            parts.append(step_section(record, by_step.pop(record.get("step"), []), run_dir,
                                      subgoals))
        elif record.get("type") == "event" and record.get("step") not in step_numbers:
            parts.append(event_html(record))
    return "".join(parts)


def render_report(records: list[dict[str, Any]], run_dir: Path) -> str:
    header = header_of(records)
    summary = next((r for r in records if r.get("type") == "summary"), None)
    subgoals = list(header.get("subgoals") or [])
    title = escape(str(header.get("instruction") or "episode")[:120])
    return ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
            f"<title>BrainNav: {title}</title><style>{STYLE}</style></head><body>"
            f"{header_section(header)}{summary_section(summary)}{subgoals_section(subgoals)}"
            f"{map_section(run_dir, records)}{body_sections(records, run_dir, subgoals)}"
            "</body></html>\n")


def write_report(run_dir: Path) -> Path:
    """Write ``run_dir/report.html`` from the run's log and images; returns its path."""
    run_dir = Path(run_dir)
    records = read_log(run_dir)
    path = run_dir / REPORT_NAME
    path.write_text(render_report(records, run_dir), encoding="utf-8")
    return path
