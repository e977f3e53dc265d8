"""Where a recording goes besides its file: the native viewer or the web viewer on 127.0.0.1.

The native viewer is a separate ``rerun`` process (it outlives the run); the web viewer is
served from this process (a gRPC server holding the data plus the viewer's web page), so it
lives as long as the process does: :func:`hold` keeps it up after the episode until Enter.
"""

from __future__ import annotations

import logging
import os
import shutil
import socket
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

from brainnav.errors import MissingDependencyError, UsageError
from brainnav.viewer import EXTRA_HINT, quiet_rerun, rerun_available

log = logging.getLogger(__name__)

ViewMode = Literal["auto", "native", "web"]
VIEW_MODES: tuple[str, ...] = ("auto", "native", "web")
GRPC_PORT = 9876  # Rerun's defaults
WEB_PORT = 9090
NATIVE_START = 8.0  # seconds the native viewer may take to start listening


@dataclass(frozen=True)
class LiveOptions:
    """How to watch live: ``auto`` picks native where there is a display, else web."""

    mode: ViewMode = "auto"
    grpc_port: int = GRPC_PORT
    web_port: int = WEB_PORT

    def resolved(self) -> Literal["native", "web"]:
        if self.mode != "auto":
            return self.mode
        return "native" if has_display() else "web"


def has_display() -> bool:
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def require_rerun() -> None:
    """MissingDependencyError naming the extra when rerun-sdk is missing (before anything
    runs)."""
    if not rerun_available():
        raise MissingDependencyError("rerun-sdk (the viewer)", "view")


def rerun_executable() -> str | None:
    """The ``rerun`` viewer binary: on PATH, else beside this Python (an unactivated venv)."""
    found = shutil.which("rerun")
    if found:
        return found
    beside = Path(sys.executable).with_name("rerun")
    return str(beside) if beside.exists() else None


@dataclass
class LiveSink:
    """A live destination opened for a recording: its sinks and what to tell the user."""

    mode: Literal["native", "web"]
    sinks: list[Any]
    address: str  # where to look: the web page, or the native viewer's gRPC address

    def describe(self) -> str:
        if self.mode == "web":
            return f"Rerun web viewer: {self.address} (serving on 127.0.0.1)"
        return f"Rerun viewer opened (streaming to {self.address})"


def open_live(options: LiveOptions) -> LiveSink:
    """Start the viewer (native) or the servers (web) and give the sinks to stream into."""
    quiet_rerun()
    import rerun as rr

    mode = options.resolved()
    url = f"rerun+http://127.0.0.1:{options.grpc_port}/proxy"
    if mode == "native":
        executable = rerun_executable()
        if executable is None:
            raise UsageError(f"no `rerun` viewer executable found ({EXTRA_HINT})")
        if _start_native(executable, options.grpc_port):
            return LiveSink("native", [rr.GrpcSink(url)], url)
        # a display that cannot be used (a stale DISPLAY over SSH): logging to a viewer that
        # never listens would stall every step, so watch in the browser instead
        log.warning("the native Rerun viewer did not start (is the display usable?); serving "
                    "the web viewer instead")
    for port in (options.grpc_port, options.web_port):  # Rerun binds later, and quietly
        _check_free(port)
    server = rr.GrpcServerSink(bind_ip="127.0.0.1", port=options.grpc_port)
    rr.serve_web_viewer(web_port=options.web_port, open_browser=False, connect_to=url)
    return LiveSink("web", [server], f"http://127.0.0.1:{options.web_port}")


def _check_free(port: int) -> None:
    with socket.socket() as probe:
        try:
            probe.bind(("127.0.0.1", port))
        except OSError as error:
            raise UsageError(f"port {port} on 127.0.0.1 is in use ({error.strerror}); choose "
                             "others with --grpc-port and --web-port") from None


def _start_native(executable: str, port: int, wait: float = NATIVE_START) -> bool:
    """Start the native viewer listening on ``port``; whether it listens within ``wait`` s.
    Our own process, not rr.spawn (which does nothing without a global recording): it
    outlives the run, in its own session so Ctrl-C on the run leaves it open."""
    viewer = subprocess.Popen([executable, "--port", str(port)], stdin=subprocess.DEVNULL,
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                              start_new_session=True)
    deadline = time.monotonic() + wait
    while time.monotonic() < deadline and viewer.poll() is None:
        try:
            socket.create_connection(("127.0.0.1", port), timeout=0.2).close()
            return True
        except OSError:
            time.sleep(0.1)
    if viewer.poll() is None:
        viewer.terminate()
    return False


def hold(sink: LiveSink | None) -> None:
    """Keep a web viewer serving after the episode until Enter, end of input or Ctrl-C (a
    native viewer is its own process and needs nothing)."""
    if sink is None or sink.mode != "web" or sys.stdin is None or sys.stdin.closed:
        return
    print(f"the viewer keeps serving at {sink.address}; press Enter to stop", flush=True)
    try:
        sys.stdin.readline()
    except (OSError, ValueError, KeyboardInterrupt):  # Ctrl-C ends the watching, not the run
        print()
