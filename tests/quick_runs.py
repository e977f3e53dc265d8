"""Options for tests of ``brainnav run`` that read what an episode did (its log, its summary,
its exit code), not its reports."""

from __future__ import annotations

from pathlib import Path


def no_reports(folder: Path) -> list[str]:
    """``brainnav run`` options that leave the reports out (map.png, the step maps,
    report.html, episode.rrd): a second or more at the end of every episode. The run config
    they name is written in ``folder``."""
    config = folder / "no-reports.toml"
    config.write_text("[run]\nreports = false\n", encoding="utf-8")
    return ["--config", str(config)]
