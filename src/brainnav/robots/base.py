"""The robot interface lives in :mod:`brainnav.interfaces.robot`; robots import it from here too."""

from brainnav.interfaces.robot import Capability, Robot

__all__ = ["Capability", "Robot"]
