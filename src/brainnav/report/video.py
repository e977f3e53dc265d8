"""``episode.mp4``: one frame per step, the four views beside the map as it was at that step,
with the step's action and thought as a caption.

The encoder is the ffmpeg binary inside ``imageio-ffmpeg`` (the ``video`` extra, imported
lazily); without it an animated ``episode.gif`` is written with Pillow instead. Frames come from
the run folder's files: the views in ``images/`` and the per-step maps in ``maps/`` (drawn by
the report; drawn here when missing), so the video costs little beyond encoding.
"""

from __future__ import annotations

import logging
import textwrap
from collections.abc import Iterator
from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw, ImageFont

from brainnav.episode import Episode, StepRecord, read_episode
from brainnav.report.maps import step_map_name
from brainnav.types import Direction

log = logging.getLogger(__name__)

VIDEO_NAME = "episode.mp4"
GIF_NAME = "episode.gif"
VIEW_SIZE = (320, 240)  # each view's tile (the project's default image size)
MAP_HEIGHT = 2 * VIEW_SIZE[1]  # the map beside the 2x2 views, as tall as they are
CAPTION_HEIGHT = 72
SECONDS_PER_STEP = 1.0
VIEW_ORDER = tuple(d.label for d in Direction)


def have_ffmpeg() -> bool:
    try:
        import imageio_ffmpeg  # noqa: F401
    except ImportError:
        return False
    return True


def _open(run_dir: Path, relative: str | None) -> Image.Image | None:
    if not relative or not (run_dir / relative).is_file():
        return None
    with Image.open(run_dir / relative) as image:
        return image.convert("RGB")


def _views(step: StepRecord, run_dir: Path) -> Image.Image:
    tiles = Image.new("RGB", (2 * VIEW_SIZE[0], 2 * VIEW_SIZE[1]), (230, 230, 230))
    draw = ImageDraw.Draw(tiles)
    for index, name in enumerate(VIEW_ORDER):
        at = ((index % 2) * VIEW_SIZE[0], (index // 2) * VIEW_SIZE[1])
        image = _open(run_dir, step.images.get(name))
        if image is not None:
            tiles.paste(image.resize(VIEW_SIZE), at)
        draw.rectangle((at[0], at[1], at[0] + 58, at[1] + 14), fill=(0, 0, 0))
        draw.text((at[0] + 3, at[1] + 2), name.upper(), fill=(255, 255, 0))
    return tiles


def _map(step: StepRecord, run_dir: Path) -> Image.Image:
    image = _open(run_dir, step_map_name(step.step))
    if image is None:
        return Image.new("RGB", (MAP_HEIGHT, MAP_HEIGHT), (255, 255, 255))
    width = round(image.width * MAP_HEIGHT / image.height)
    return image.resize((width, MAP_HEIGHT))


def caption(step: StepRecord, width_chars: int) -> list[str]:
    """The step's number, action and commands, then its thought, wrapped to the frame."""
    collided = any(m.collided for m in step.motion)
    if step.decision is not None:
        action = step.decision.action.describe()
        commands = ", ".join(c.value for c in step.decision.commands)
        thought = step.decision.thought
    else:
        action, commands = ("replay of a stored trajectory" if step.reused_experience
                            else "no decision"), ""
        thought = step.motion_note
    first = f"step {step.step}: {action}" + (f" [{commands}]" if commands else "")
    if collided:
        first += "  COLLISION"
    if step.veto is not None:
        first += "  DEPTH VETO"
    lines = [first, *textwrap.wrap(thought, width_chars)]
    if len(lines) > 3:
        lines = [*lines[:2], textwrap.shorten(" ".join(lines[2:]), width_chars,
                                              placeholder=" ...")]
    return lines


def frame(step: StepRecord, run_dir: Path, size: tuple[int, int] | None = None) -> np.ndarray:
    """One video frame (RGB, height x width x 3); ``size`` forces the frame's size."""
    views, plan = _views(step, run_dir), _map(step, run_dir)
    width = views.width + plan.width
    width += width % 2  # H.264 wants even sizes
    height = views.height + CAPTION_HEIGHT
    canvas = Image.new("RGB", (width, height), (255, 255, 255))
    canvas.paste(views, (0, 0))
    canvas.paste(plan, (views.width, 0))
    draw = ImageDraw.Draw(canvas)
    font = ImageFont.load_default(size=15)
    for row, line in enumerate(caption(step, width // 8)):
        draw.text((8, views.height + 6 + 21 * row), line, fill=(200, 0, 0) if row == 0 and (
            "COLLISION" in line or "VETO" in line) else (20, 20, 20), font=font)
    if size is not None and canvas.size != size:
        canvas = canvas.resize(size)
    return np.asarray(canvas)


def frames(episode: Episode, run_dir: Path) -> Iterator[np.ndarray]:
    """The frames in step order, all the size of the first."""
    size: tuple[int, int] | None = None
    for step in episode.steps:
        image = frame(step, run_dir, size)
        size = size or (image.shape[1], image.shape[0])
        yield image


def _write_mp4(episode: Episode, run_dir: Path, path: Path, fps: float) -> None:
    import imageio_ffmpeg

    writer = None
    try:
        for image in frames(episode, run_dir):
            if writer is None:
                writer = imageio_ffmpeg.write_frames(
                    str(path), (image.shape[1], image.shape[0]), fps=fps, codec="libx264",
                    pix_fmt_out="yuv420p", quality=6, macro_block_size=2,
                    ffmpeg_log_level="error")
                writer.send(None)  # start the encoder
            writer.send(np.ascontiguousarray(image))
    finally:
        if writer is not None:
            writer.close()


def _write_gif(episode: Episode, run_dir: Path, path: Path, fps: float) -> None:
    images = [Image.fromarray(f) for f in frames(episode, run_dir)]
    images[0].save(path, save_all=True, append_images=images[1:],
                   duration=round(1000 / fps), loop=0)


def write_video(run_dir: str | Path, episode: Episode | None = None, *,
                fps: float = 1 / SECONDS_PER_STEP, gif: bool | None = None) -> Path | None:
    """Write ``episode.mp4`` (``episode.gif`` without imageio-ffmpeg, or when ``gif``) from
    the run folder; returns its path, or None for an episode without steps."""
    run_dir = Path(run_dir)
    episode = episode or read_episode(run_dir)
    if not episode.steps:
        return None
    _ensure_step_maps(episode, run_dir)
    as_gif = (not have_ffmpeg()) if gif is None else gif
    path = run_dir / (GIF_NAME if as_gif else VIDEO_NAME)
    if as_gif:
        log.info("imageio-ffmpeg is not installed (pip install 'brainnav[video]'): "
                 "writing %s instead of an MP4", path.name)
        _write_gif(episode, run_dir, path, fps)
    else:
        _write_mp4(episode, run_dir, path, fps)
    return path


def _ensure_step_maps(episode: Episode, run_dir: Path) -> None:
    if all((run_dir / step_map_name(s.step)).is_file() for s in episode.steps):
        return
    from brainnav.report.html import write_step_maps

    write_step_maps(episode, run_dir)
