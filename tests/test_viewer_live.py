"""`brainnav run --view` without a display: the web viewer is served on 127.0.0.1 (HTTP 200
from its port) while the run streams, keeps serving after it until Enter, then shuts down."""

from __future__ import annotations

import os
import socket
import subprocess
import sys
import urllib.error
import urllib.request
from pathlib import Path

import pytest

from brainnav.viewer import RECORDING_NAME

pytest.importorskip("rerun", reason="the view extra (rerun-sdk) is not installed")


def _free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return int(probe.getsockname()[1])


def _status(url: str) -> int | None:
    try:
        with urllib.request.urlopen(url, timeout=10) as reply:
            return int(reply.status)
    except (urllib.error.URLError, ConnectionError, TimeoutError):
        return None


def test_run_view_serves_the_web_viewer_then_shuts_it_down(tmp_path: Path) -> None:
    web, grpc = _free_port(), _free_port()
    out = tmp_path / "run"
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    env |= {"RERUN_ANALYTICS": "off", "PYTHONPATH": os.pathsep.join(sys.path)}
    process = subprocess.Popen(
        [sys.executable, "-m", "brainnav", "run", "--task", "paper-1", "--max-steps", "2",
         "--no-experience", "--width", "64", "--height", "48", "--out", str(out), "--view",
         "--web-port", str(web), "--grpc-port", str(grpc)],
        stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        env=env)
    try:
        assert process.stdout is not None and process.stdin is not None
        lines = []
        for line in process.stdout:  # the run's lines, then the viewer's last one
            lines.append(line)
            if "keeps serving" in line:
                break
        assert any(line.startswith("step  1") for line in lines), lines
        address = f"http://127.0.0.1:{web}"
        assert address in lines[-1]
        assert _status(address) == 200  # the web viewer's page, served from the run
        process.stdin.write("\n")  # Enter: stop watching
        process.stdin.flush()
        _, err = process.communicate(timeout=60)
    finally:
        if process.poll() is None:
            process.kill()
            process.wait()
    assert process.returncode == 0, err
    assert f"Rerun web viewer: {address}" in err
    assert _status(address) is None  # shut down with the process
    assert (out / RECORDING_NAME).stat().st_size > 0  # the file was written alongside
