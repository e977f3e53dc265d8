"""Where the evaluation's generators ask whether the oracle can finish a task.

The lattice planner itself is :mod:`brainnav.baselines.lattice` (the oracle's, beside it, so
that the evaluation imports the baselines and not the other way round).
:func:`oracle_can_finish` is its plan-only check (fewest moves within the step budget);
:func:`oracle_finishes` adds, for a task with a walking person to follow, an oracle episode
run headless: the check every generator should call on the tasks it emits.
"""

from __future__ import annotations

from brainnav.baselines.lattice import oracle_can_finish
from brainnav.eval.generate import oracle_finishes

__all__ = ["oracle_can_finish", "oracle_finishes"]
