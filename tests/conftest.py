"""Shared fixtures, the network guard (no test reaches a host beyond this machine) and the fast
lane's guard (no test outside the ``slow`` marker starts a world, a process, a server or an
evaluation).

The guard is installed when pytest starts (before collection) and patches the socket layer
every HTTP client ends in (``socket.getaddrinfo``, ``socket.socket.connect``/``connect_ex``):
a connection to anything but 127.0.0.0/8, ::1 or localhost is refused with
:class:`OutsideHostRefused`. Because client libraries turn such errors into their own (openai
into a retried ``APIConnectionError``), a refusal is also remembered and fails the test at
teardown, so code that swallows the error cannot pass either.
"""

from __future__ import annotations

import contextlib
import copy
import functools
import importlib.util
import ipaddress
import os
import socket
import threading
from collections.abc import Iterator
from typing import Any

import pytest

os.environ.setdefault("MUJOCO_GL", "egl")

from brainnav.scene.schema import SceneSpec

pytest_plugins = ["pytester"]  # test_models_guard runs a small suite under the guard


class OutsideHostRefused(ConnectionRefusedError):
    """A test tried to reach a host other than this machine."""


class NetworkGuard:
    """Refuses and remembers connections beyond the loopback interface."""

    def __init__(self) -> None:
        self.refused: list[str] = []
        self._lock = threading.Lock()
        self._saved: dict[str, Any] = {}

    @staticmethod
    def is_local(host: object) -> bool:
        if host is None:
            return True  # getaddrinfo(None, port): the local (passive) address
        name = (host.decode() if isinstance(host, bytes) else str(host)).strip("[]").lower()
        if name in ("", "localhost", "ip6-localhost") or name.endswith(".localhost"):
            return True
        try:
            address = ipaddress.ip_address(name.split("%")[0])
        except ValueError:
            return name == socket.gethostname().lower()
        return address.is_loopback or address.is_unspecified

    def refuse(self, what: str) -> OutsideHostRefused:
        with self._lock:
            self.refused.append(what)
        return OutsideHostRefused(f"the test network guard refuses {what}: tests talk to "
                                  "127.0.0.1 only (use brainnav.models.scripted.ScriptedServer)")

    def install(self) -> None:
        original_getaddrinfo = socket.getaddrinfo
        original_connect = socket.socket.connect
        original_connect_ex = socket.socket.connect_ex
        self._saved = {"getaddrinfo": original_getaddrinfo, "connect": original_connect,
                       "connect_ex": original_connect_ex}
        guard = self

        def getaddrinfo(host: Any, port: Any, *args: Any, **kwargs: Any) -> Any:
            if not guard.is_local(host):
                raise guard.refuse(f"a lookup of {host}:{port}")
            return original_getaddrinfo(host, port, *args, **kwargs)

        def outside(sock: socket.socket, address: Any) -> str | None:
            if sock.family in (socket.AF_INET, socket.AF_INET6) and isinstance(address, tuple) \
                    and not guard.is_local(address[0]):
                return f"a connection to {address[0]}:{address[1]}"
            return None

        def connect(sock: socket.socket, address: Any) -> None:
            if (what := outside(sock, address)) is not None:
                raise guard.refuse(what)
            original_connect(sock, address)

        def connect_ex(sock: socket.socket, address: Any) -> int:
            if (what := outside(sock, address)) is not None:
                raise guard.refuse(what)
            return original_connect_ex(sock, address)

        socket.getaddrinfo = getaddrinfo  # type: ignore[assignment]
        socket.socket.connect = connect  # type: ignore[method-assign]
        socket.socket.connect_ex = connect_ex  # type: ignore[method-assign]

    def uninstall(self) -> None:
        if self._saved:
            socket.getaddrinfo = self._saved["getaddrinfo"]
            socket.socket.connect = self._saved["connect"]  # type: ignore[method-assign]
            socket.socket.connect_ex = self._saved["connect_ex"]  # type: ignore[method-assign]
            self._saved = {}

    def take(self) -> list[str]:
        """The refusals since the last take (and forget them)."""
        with self._lock:
            refused, self.refused = self.refused, []
        return refused


GUARD = NetworkGuard()


def pytest_configure(config: pytest.Config) -> None:
    GUARD.install()
    LANE.install()


def pytest_unconfigure(config: pytest.Config) -> None:
    LANE.uninstall()
    GUARD.uninstall()


@pytest.fixture
def network_guard() -> NetworkGuard:
    """The guard itself, for the test that proves it works (it takes its own refusals)."""
    return GUARD


@pytest.fixture(autouse=True)
def _no_outside_hosts() -> Iterator[None]:
    yield
    refused = GUARD.take()
    if refused:
        # (a thread an earlier test left running could be the culprit: the message says what)
        pytest.fail("a host beyond 127.0.0.1 was asked for during this test: "
                    + "; ".join(refused), pytrace=False)

# ------------------------------------------------------------------ the fast lane
# `pytest -m "not slow"` runs in under a minute. A test is marked slow (pytestmark for a whole
# module, @pytest.mark.slow for one test, or by taking one of SLOW_FIXTURES) when it starts a
# MuJoCo world, a subprocess or child process, a server (the scripted model server, a ROS 2
# node, the fake Limo chassis on its pseudo-terminal) or an evaluation, or when it takes
# seconds for another reason (procedural suites built by the dozen). LaneGuard holds the
# first part to the marker.

#: Fixtures that start one of those, by name wherever tests/ defines them: a test that takes
#: one, itself or through another fixture, is marked slow at collection.
SLOW_FIXTURES = frozenset({
    "chassis", "slipping",  # the fake Limo chassis (a serial device on a pty, in real time)
    "sim", "world", "lab_runs",  # MuJoCo worlds
    "server", "model_server", "ros_server", "nav2_server", "served",  # servers, ROS 2 nodes
    "evaluation", "sweep",  # evaluations shared by a module's tests
})


@pytest.hookimpl(tryfirst=True)  # before -m deselects by the marker
def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    for item in items:
        if SLOW_FIXTURES.intersection(getattr(item, "fixturenames", ())):
            item.add_marker(pytest.mark.slow)


class SlowWork(RuntimeError):
    """A test outside the ``slow`` marker started what only slow tests may start."""


class LaneGuard:
    """Watches what the fast lane keeps out: a MuJoCo world, a subprocess or child process, a
    bound socket, a ROS 2 context, the fake Limo chassis, an evaluation's episode.

    The patches are installed once, when pytest starts, so that names test modules import
    (``from brainnav.sim.world import SimWorld``) are the watched ones. While a test not
    marked ``slow`` runs, each such start is remembered; in the fast lane it also raises
    :class:`SlowWork` and fails the test at teardown (so code that swallows the error cannot
    pass either); in a full run it is a warning that names the test and what it started."""

    def __init__(self) -> None:
        self.watching = False  # a test not marked slow is running
        self.refusing = False  # ... in the fast lane
        self.started: list[str] = []
        self._lock = threading.Lock()
        self._undo: list[tuple[Any, str, Any]] = []

    def saw(self, what: str) -> None:
        if not self.watching:
            return
        with self._lock:
            self.started.append(what)
        if self.refusing:
            raise SlowWork(f"{what} in a test not marked slow: mark it @pytest.mark.slow "
                           "(tests/conftest.py says what belongs in the fast lane)")

    def _wrap(self, owner: Any, name: str, what: str) -> None:
        original = getattr(owner, name)
        guard = self

        @functools.wraps(original)
        def watched(*args: Any, **kwargs: Any) -> Any:
            guard.saw(what)
            return original(*args, **kwargs)

        self._undo.append((owner, name, original))
        setattr(owner, name, watched)

    def _wrap_bind(self) -> None:
        original = socket.socket.bind
        guard = self

        def bind(sock: socket.socket, address: Any) -> None:
            if sock.family in (socket.AF_INET, socket.AF_INET6, socket.AF_UNIX):
                guard.saw("a server socket")
            original(sock, address)

        self._undo.append((socket.socket, "bind", original))
        socket.socket.bind = bind  # type: ignore[method-assign]

    def install(self) -> None:
        import multiprocessing.process
        import platform
        import subprocess

        # a library asking what machine this is (openai's client headers run `uname -p`,
        # once a process) starts no subprocess of a test's: ask first
        platform.platform()
        self._wrap(subprocess.Popen, "__init__", "a subprocess")
        self._wrap(multiprocessing.process.BaseProcess, "start", "a child process")
        self._wrap_bind()
        with _unless_an_extra_is_missing():
            from brainnav.sim import world

            # its model's compilation, not SimWorld(): a scene refused before it is cheap
            self._wrap(world, "_compile", "a MuJoCo world")
        with _unless_an_extra_is_missing():
            from brainnav.eval import run

            self._wrap(run, "run_job", "an evaluation's episode")
        with _unless_an_extra_is_missing():
            from brainnav.robots.limo_protocol import FakeChassis

            self._wrap(FakeChassis, "start", "the fake Limo chassis")
        if importlib.util.find_spec("rclpy") is not None:
            with _unless_an_extra_is_missing():
                import rclpy

                self._wrap(rclpy, "init", "a ROS 2 context")

    def uninstall(self) -> None:
        for owner, name, original in reversed(self._undo):
            setattr(owner, name, original)
        self._undo = []

    def take(self) -> list[str]:
        with self._lock:
            started, self.started = self.started, []
        return started


@contextlib.contextmanager
def _unless_an_extra_is_missing() -> Iterator[None]:
    """Skips a watch whose library is not installed (mujoco, pyserial, rclpy's own libraries);
    a BrainNav module that moved is an error, not a watch silently gone."""
    try:
        yield
    except ImportError as error:
        if (error.name or "").split(".")[0] == "brainnav":
            raise


LANE = LaneGuard()
FAILED = pytest.StashKey[bool]()


def fast_lane(config: pytest.Config) -> bool:
    """Whether this run leaves the slow tests out (``-m "not slow"``, alone or with more)."""
    return "not slow" in " ".join(str(config.getoption("markexpr", "") or "").split())


# hooks rather than an autouse fixture: a module or session fixture is set up before any
# function fixture of its first test, and what it starts counts for that test
@pytest.hookimpl(wrapper=True)
def pytest_runtest_setup(item: pytest.Item) -> Iterator[None]:
    LANE.take()
    LANE.watching = item.get_closest_marker("slow") is None
    LANE.refusing = LANE.watching and fast_lane(item.config)
    return (yield)


@pytest.hookimpl(wrapper=True)
def pytest_runtest_makereport(item: pytest.Item, call: pytest.CallInfo[None]
                              ) -> Iterator[pytest.TestReport]:
    report: pytest.TestReport = yield
    if report.failed:
        item.stash[FAILED] = True
    return report


@pytest.hookimpl(wrapper=True)
def pytest_runtest_teardown(item: pytest.Item, nextitem: pytest.Item | None) -> Iterator[None]:
    try:
        return (yield)
    finally:
        LANE.watching = LANE.refusing = False
        started = sorted(set(LANE.take()))
        if started:
            message = f"{item.nodeid} starts {', '.join(started)} but is not marked slow"
            if not fast_lane(item.config):
                item.warn(pytest.PytestWarning(message))
            elif not item.stash.get(FAILED, False):  # (a test failed by SlowWork already says)
                pytest.fail(message, pytrace=False)


@pytest.fixture(scope="session")
def no_reports(tmp_path_factory: pytest.TempPathFactory) -> list[str]:
    """``brainnav run`` options that leave the reports out (quick_runs.no_reports), for a
    test that reads only what the run did."""
    from quick_runs import no_reports

    return no_reports(tmp_path_factory.mktemp("no-reports"))


BOX_ROOM = {
    "name": "box-room",
    "description": "a 4 x 4 m room with a box and a blue trash can",
    "start": {"x": 0.0, "y": 0.0, "heading": 0},
    "rooms": [{"name": "room", "x": -2.0, "y": -2.0, "width": 4.0, "depth": 4.0,
               "doors": [{"side": "east", "offset": 2.0, "width": 1.0}]}],
    "objects": [
        {"id": "box", "category": "box", "x": 0.0, "y": 1.2},
        {"id": "bin", "category": "trash_can", "colour": "blue", "x": 0.6, "y": -1.3},
        {"id": "chair", "category": "chair", "colour": "red", "x": -1.3, "y": -1.2,
         "heading": 90},
    ],
}


@pytest.fixture
def box_room_data() -> dict:
    return copy.deepcopy(BOX_ROOM)


@pytest.fixture
def box_room() -> SceneSpec:
    return SceneSpec.model_validate(BOX_ROOM)
