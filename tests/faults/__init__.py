"""Fault injection: signals sent to real subprocesses, motion beyond the robot's limits, a
motion that overruns its time budget, and a link that drops, against the fake Limo chassis,
the embedded simulator and ``brainnav sim serve``."""
