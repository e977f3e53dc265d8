"""BrainNav: zero-shot vision-and-language navigation with a bio-inspired five-module agent.

Importing the package opens nothing (no simulator, robot or network); it only registers the
Gymnasium environment ``BrainNav/Sim-v0``, whose code loads on first ``gymnasium.make``.
"""

from __future__ import annotations

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("brainnav")
except PackageNotFoundError:  # running from a source tree that is not installed
    __version__ = "0.0.0+unknown"


def _register_environments() -> None:
    try:
        import gymnasium
    except ImportError:  # gymnasium is a core dependency; tolerate a partial install
        return
    if "BrainNav/Sim-v0" not in gymnasium.registry:
        gymnasium.register(id="BrainNav/Sim-v0", entry_point="brainnav.sim.env:BrainNavSimEnv")


_register_environments()
