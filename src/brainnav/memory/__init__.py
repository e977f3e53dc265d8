"""Hippocampal Memory Center: history, recall, backtracking and experience reuse."""

from brainnav.memory.experience import Experience, ExperienceStore, default_memory_path
from brainnav.memory.hippocampus import Memory, Recall, RememberedObject, StepMemory

__all__ = ["Experience", "ExperienceStore", "Memory", "Recall", "RememberedObject",
           "StepMemory", "default_memory_path"]
