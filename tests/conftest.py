"""Shared fixtures, and the network guard: no test reaches a host beyond this machine.

The guard is installed when pytest starts (before collection) and patches the socket layer
every HTTP client ends in (``socket.getaddrinfo``, ``socket.socket.connect``/``connect_ex``):
a connection to anything but 127.0.0.0/8, ::1 or localhost is refused with
:class:`OutsideHostRefused`. Because client libraries turn such errors into their own (openai
into a retried ``APIConnectionError``), a refusal is also remembered and fails the test at
teardown, so code that swallows the error cannot pass either.
"""

from __future__ import annotations

import copy
import ipaddress
import os
import socket
import threading
from collections.abc import Iterator
from typing import Any

import pytest

os.environ.setdefault("MUJOCO_GL", "egl")

from brainnav.sim.schema import SceneSpec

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


def pytest_unconfigure(config: pytest.Config) -> None:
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
