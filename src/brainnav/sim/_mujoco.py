"""Import MuJoCo lazily, with headless rendering chosen before the first import."""

from __future__ import annotations

import os
import sys
from typing import Any

from brainnav.errors import MissingDependencyError


def _load() -> Any:
    if sys.platform.startswith("linux") and not os.environ.get("DISPLAY"):
        # EGL renders on Mesa's CPU driver with no extra packages (see docs/simulator.md)
        os.environ.setdefault("MUJOCO_GL", "egl")
    try:
        import mujoco as module
    except ImportError as error:
        raise MissingDependencyError("mujoco", "sim") from error
    return module


class _Lazy:
    """Stands for the ``mujoco`` module and imports it on first attribute access."""

    _module: Any = None

    def __getattr__(self, name: str) -> Any:
        if _Lazy._module is None:
            _Lazy._module = _load()
        return getattr(_Lazy._module, name)


mujoco: Any = _Lazy()
