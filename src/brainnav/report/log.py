"""Moved: the episode record is :mod:`brainnav.episode` (writer, typed records, reader).

Kept so that code written against the old name still finds the writer; read logs with
:func:`brainnav.episode.read_episode`.
"""

from brainnav.episode import IMAGE_DIR, LOG_NAME, EpisodeWriter

EpisodeLog = EpisodeWriter

__all__ = ["IMAGE_DIR", "LOG_NAME", "EpisodeLog"]
