"""Named implementations of each interface, imported only when one is chosen.

Each table maps a name to ``"module:factory"``; a factory takes a :class:`Components` and
returns the implementation. Heavy or optional packages (MuJoCo, rclpy, openai, pyserial) are
imported by the factory's module, never here, so choosing ``sim`` never loads ROS and
``brainnav --help`` loads nothing.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from brainnav.errors import UsageError

if TYPE_CHECKING:
    from brainnav.goals import Goal
    from brainnav.robots.base import Robot
    from brainnav.runner import RunOptions
    from brainnav.sim.layout import Layout


@dataclass(frozen=True)
class Components:
    """What a factory may need: the options, and what has been built so far."""

    options: RunOptions
    scene: str | None = None
    robot: Robot | None = None
    goals: tuple[Goal, ...] = ()
    layout: Layout | None = None  # the scene's geometry when the robot is simulated
    extras: dict[str, Any] = field(default_factory=dict)


ROBOTS: dict[str, str] = {
    "sim": "brainnav.robots.sim:from_components",
    "limo": "brainnav.robots.limo:from_components",
    "ros2": "brainnav.robots.ros2:from_components",
}
PERCEIVERS: dict[str, str] = {
    "ground-truth": "brainnav.perception.ground_truth:from_components",
    "free-space": "brainnav.perception.ground_truth:free_space_from_components",
    "blind": "brainnav.perception.ground_truth:blind_from_components",
    "vlm": "brainnav.perception.vlm:from_components",
}
DECISIONS: dict[str, str] = {
    "rule": "brainnav.decision.rule:from_components",
    "reactive": "brainnav.decision.reactive:from_components",
    "llm": "brainnav.decision.llm:from_components",
    "mapgpt": "brainnav.baselines.mapgpt:from_components",
    "oracle": "brainnav.baselines.oracle:from_components",
    "random": "brainnav.baselines.random_walk:from_components",
}

#: A brain is a (perceiver, decision centre) pair; ``--perception``/``--decision`` mix them.
BRAINS: dict[str, tuple[str, str]] = {
    "rule": ("ground-truth", "rule"),
    "llm": ("vlm", "llm"),
}
#: An agent is a composition; None keeps what the brain chose. Baselines add themselves here.
AGENTS: dict[str, tuple[str | None, str | None]] = {
    "brainnav": (None, None),
    # MapGPT is a single expert: images go straight to its model, the simulator's navigation
    # graph (free space) gives its options, and there is no separate perception step
    "mapgpt": ("free-space", "mapgpt"),
    "oracle": ("ground-truth", "oracle"),
    "random": ("free-space", "random"),
}


def load(table: dict[str, str], name: str, what: str) -> Callable[[Components], Any]:
    """The factory registered under ``name``; a clear error for an unknown one."""
    if name not in table:
        raise UsageError(f"unknown {what} {name!r}; one of {', '.join(sorted(table))}")
    module_name, _, attribute = table[name].partition(":")
    module = importlib.import_module(module_name)
    factory: Callable[[Components], Any] = getattr(module, attribute)
    return factory
