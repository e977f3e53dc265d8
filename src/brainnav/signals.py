"""SIGTERM and SIGHUP end a command the way Ctrl-C does.

``timeout``, ``kill`` and systemd send SIGTERM; a dropped SSH session sends SIGHUP. Left alone,
either kills the process on the spot: no zero velocity, no summary, the last motor command
still playing. Inside :func:`stop_on_signals` they raise :class:`SignalInterrupt`, a
:class:`KeyboardInterrupt`, so everything Ctrl-C runs runs for them too: the closed loops'
``finally`` commands zero, the agent writes the summary with the signal's reason, the robot
stops and closes, and the CLI exits with 128 + the signal number (:func:`exit_code_of`: 130
SIGINT, 143 SIGTERM, 129 SIGHUP).

The first signal raises. While its exception unwinds, a later SIGTERM or SIGHUP is ignored, so
the stop and the summary complete (SIGKILL still ends everything); a second Ctrl-C raises
again, as it always did. :func:`deferred` holds a signal's exception until a block ends, so it
never lands between the bytes of a motor frame or inside the summary being written. A signal
the parent process ignores (``nohup`` ignores SIGHUP) stays ignored.
"""

from __future__ import annotations

import signal
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from types import FrameType

__all__ = ["SignalInterrupt", "deferred", "describe", "exit_code_of", "reason_of",
           "stop_on_signals"]

#: The reason an episode summary gives when a signal ended it.
REASONS: dict[int, str] = {int(signal.SIGINT): "interrupted", int(signal.SIGTERM): "terminated"}
if hasattr(signal, "SIGHUP"):  # not on Windows
    REASONS[int(signal.SIGHUP)] = "hung up"


class SignalInterrupt(KeyboardInterrupt):
    """A signal asked the command to stop; ``except KeyboardInterrupt`` catches it too."""

    def __init__(self, signum: int) -> None:
        self.signum = int(signum)
        super().__init__(signal.Signals(self.signum).name)

    def __reduce__(self) -> tuple[object, ...]:  # survives a worker process's pickle
        return (type(self), (self.signum,))

    @property
    def name(self) -> str:
        return signal.Signals(self.signum).name

    @property
    def reason(self) -> str:
        return REASONS.get(self.signum, "interrupted")

    @property
    def exit_code(self) -> int:
        return 128 + self.signum


def reason_of(interrupt: BaseException) -> str:
    """The summary's reason: "interrupted" (Ctrl-C), "terminated" (SIGTERM), "hung up"."""
    return interrupt.reason if isinstance(interrupt, SignalInterrupt) else "interrupted"


def exit_code_of(interrupt: BaseException) -> int:
    """128 + the signal number; 130 for a plain KeyboardInterrupt."""
    return interrupt.exit_code if isinstance(interrupt, SignalInterrupt) else 130


def describe(interrupt: BaseException) -> str:
    """"Ctrl-C" or the signal's name, for messages."""
    if isinstance(interrupt, SignalInterrupt) and interrupt.signum != signal.SIGINT:
        return interrupt.name
    return "Ctrl-C"


@dataclass
class _State:
    stopping: bool = False  # a signal's exception is unwinding
    pending: int | None = None  # a signal that came inside deferred()
    depth: int = 0  # nesting of deferred() on the main thread


_state = _State()


def _on_main_thread() -> bool:
    return threading.current_thread() is threading.main_thread()


def _handle(signum: int, frame: FrameType | None) -> None:
    if _state.stopping and signum != signal.SIGINT:
        return  # already stopping: let the zero velocity and the summary go out
    if _state.depth:
        if _state.pending is None or signum == signal.SIGINT:
            _state.pending = signum
        return
    _state.stopping = True
    raise SignalInterrupt(signum)


@contextmanager
def deferred() -> Iterator[None]:
    """Hold a signal's exception until the block ends (no-op off the main thread, where
    signals are never delivered, and outside :func:`stop_on_signals`)."""
    if not _on_main_thread():
        yield
        return
    _state.depth += 1
    try:
        yield
    finally:
        _state.depth -= 1
        if not _state.depth and _state.pending is not None:
            signum, _state.pending = _state.pending, None
            _state.stopping = True
            raise SignalInterrupt(signum)


def _default(signum: int) -> object:
    return signal.default_int_handler if signum == signal.SIGINT else signal.SIG_DFL


@contextmanager
def stop_on_signals() -> Iterator[None]:
    """Within the block SIGINT, SIGTERM and SIGHUP raise :class:`SignalInterrupt`; the
    previous handlers come back afterwards. Only signals still at their default behaviour are
    taken over; off the main thread nothing is installed."""
    if not _on_main_thread():
        yield
        return
    previous = {}
    for signum in REASONS:
        if signal.getsignal(signum) is _default(signum):
            previous[signum] = signal.signal(signum, _handle)
    saved = (_state.stopping, _state.pending)
    _state.stopping, _state.pending = False, None
    try:
        yield
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, handler)
        _state.stopping, _state.pending = saved
