"""The robot interface lives in :mod:`brainnav.interfaces`; robots import it from here too."""

from brainnav.interfaces import Capability, Robot

__all__ = ["Capability", "Robot"]
