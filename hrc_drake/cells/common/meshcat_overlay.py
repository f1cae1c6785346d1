"""MeshcatOverlay: what the cells' Meshcat overlays share (hrc_drake/cells/sanding/overlays.py,
guided/overlays.py, bimanual/overlays.py).

A LeafSystem that draws under a Meshcat path prefix from a periodic publish event (and a forced
one), every update written into the Meshcat recording at the simulation time, so that replay.html
shows the overlays as the live page does. Subclasses declare their inputs, create their objects
and implement draw(context, t); the helpers read an input as a finite vector (None when it is
unconnected or non-finite: what it draws is then hidden) and switch visibility, including the
idle / active pair every overlay uses for a constraint's state.
"""

from __future__ import annotations

import numpy as np
from pydrake.geometry import Meshcat
from pydrake.systems.framework import Context, EventStatus, InputPort, LeafSystem


class MeshcatOverlay(LeafSystem):
    """Base of the cells' overlays (module docstring). Args: meshcat; period (s); prefix."""

    def __init__(self, meshcat: Meshcat, period: float, prefix: str = "/overlays") -> None:
        super().__init__()
        if not period > 0:
            raise ValueError(f"period must be > 0, got {period}")
        self._mc, self._p = meshcat, prefix.rstrip("/")
        self.DeclarePeriodicPublishEvent(period, 0.0, self._publish)
        self.DeclareForcedPublishEvent(self._publish)

    def draw(self, context: Context, t: float) -> None:
        raise NotImplementedError

    def _publish(self, context: Context) -> EventStatus:
        self.draw(context, context.get_time())
        return EventStatus.Succeeded()

    def path(self, name: str) -> str:
        return f"{self._p}/{name}"

    @staticmethod
    def vec(port: InputPort, context: Context) -> np.ndarray | None:
        """The input as a finite vector, or None (unconnected or non-finite)."""
        if not port.HasValue(context):
            return None
        v = np.asarray(port.Eval(context), float)
        return v if np.all(np.isfinite(v)) else None

    @classmethod
    def flag(cls, port: InputPort, context: Context) -> bool:
        """A 0/1 input as a bool (False when unconnected or non-finite)."""
        v = cls.vec(port, context)
        return bool(v is not None and v[0] > 0.5)

    def show(self, name: str, on: bool, t: float) -> None:
        self._mc.SetProperty(self.path(name), "visible", bool(on), t)

    def show_state(self, name: str, active: bool, t: float) -> None:
        """name/active shown while active, name/idle otherwise."""
        self.show(f"{name}/idle", not active, t)
        self.show(f"{name}/active", active, t)
