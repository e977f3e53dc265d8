"""Robots: the body the agent drives. Every implementation speaks :class:`Robot`."""

from brainnav.robots.base import Robot

__all__ = ["Robot"]
