"""Cerebellar Motion Execution Unit: macro actions with relative and absolute orientation."""

from brainnav.motion.unit import MotionReport, MotionUnit, turn_actions

__all__ = ["MotionReport", "MotionUnit", "turn_actions"]
