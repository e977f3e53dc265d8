"""Quick ways to run ``brainnav`` in tests: in this process where a process of its own is not
what the test is about (it saves the interpreter's start-up and the imports, a second or more
a command), and without the reports where the test reads only what the run did."""

from __future__ import annotations

import logging
import subprocess
from pathlib import Path

import pytest

from brainnav.cli.main import main


def no_reports(folder: Path) -> list[str]:
    """``brainnav run`` options that leave the reports out (map.png, the step maps,
    report.html, episode.rrd): a second or more at the end of every episode. The run config
    they name is written in ``folder``."""
    config = folder / "no-reports.toml"
    config.write_text("[run]\nreports = false\n", encoding="utf-8")
    return ["--config", str(config)]


def in_process(args: list[str], capsys: pytest.CaptureFixture[str]
               ) -> subprocess.CompletedProcess[str]:
    """``brainnav ARGS`` through :func:`brainnav.cli.main.main`, returning what a subprocess
    would: the exit code (argparse's usage errors included), stdout and stderr.

    Logging goes to this stderr as in a process of its own: the command's
    ``logging.basicConfig`` finds the root logger without pytest's handlers and adds its
    stream handler, which is taken away again afterwards."""
    capsys.readouterr()
    root = logging.getLogger()
    handlers, level = root.handlers[:], root.level
    root.handlers = []
    try:
        code = main(args)
    except SystemExit as exit:  # argparse's usage errors
        code = exit.code if isinstance(exit.code, int) else 1
    finally:
        root.handlers = handlers
        root.setLevel(level)
    out, err = capsys.readouterr()
    return subprocess.CompletedProcess(["brainnav", *args], code, out, err)
