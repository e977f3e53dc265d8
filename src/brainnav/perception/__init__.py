"""Visual Cortex Perception Engine: turns the four views into objects and free space."""

from brainnav.perception.base import Perceiver
from brainnav.perception.ground_truth import BlindPerceiver, GroundTruthPerceiver

__all__ = ["BlindPerceiver", "GroundTruthPerceiver", "Perceiver"]
