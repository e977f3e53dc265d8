"""The Prefrontal Decision Center: planning from the instruction and choosing actions.

The rule brain reads instructions with :mod:`brainnav.language`; model-backed centres read
them themselves.
"""
