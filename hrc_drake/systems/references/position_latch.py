"""PositionLatch: the automatic-mode position reference when no automatic cycle runs.

000_a0458bdf489b65e5.txt §5.3: experiments 1 and 2 use "only the manual operation"; while nobody
guides the tool, Level 3's automatic law (Eq 23) then holds it where the manual mode left it.
"""

from __future__ import annotations

import math

import numpy as np
from pydrake.systems.framework import BasicVector, Context, DiscreteValues, LeafSystem


class PositionLatch(LeafSystem):
    """The tool position latched when the automatic mode starts.

    Inputs "mode" (1: 1 manual, 0 automatic), "tool_p_W" (3). Outputs "p_ref_position" (3, from
    the discrete state), and "auto_stage", "auto_point" (1 each, always 0: no cycle), so that it
    can stand where an AutomaticCycle would.
    """

    def __init__(self, T_s: float) -> None:
        super().__init__()
        self._mode = self.DeclareVectorInputPort("mode", 1)
        self._tool = self.DeclareVectorInputPort("tool_p_W", 3)
        self._state = self.DeclareDiscreteState(4)  # [p (3), initialized]
        self.DeclarePeriodicDiscreteUpdateEvent(T_s, 0.0, self._update)
        self.DeclareVectorOutputPort("p_ref_position", 3, self._calc, {self.xd_ticket(), self._tool.ticket()})
        self.DeclareVectorOutputPort("auto_stage", 1, lambda c, o: o.SetFromVector([0.0]), {self.nothing_ticket()})
        self.DeclareVectorOutputPort("auto_point", 1, lambda c, o: o.SetFromVector([0.0]), {self.nothing_ticket()})

    def _calc(self, context: Context, out: BasicVector) -> None:
        x = context.get_discrete_state(0).get_value()
        out.SetFromVector(x[:3] if x[3] > 0.5 else self._tool.Eval(context))

    def _update(self, context: Context, ds: DiscreteValues) -> None:
        x = np.array(context.get_discrete_state(0).get_value())
        mode = float(self._mode.Eval(context)[0])
        tool = np.asarray(self._tool.Eval(context), float)
        if (x[3] < 0.5 or mode > 0.5 or not math.isfinite(mode)) and np.all(np.isfinite(tool)):
            x[:3] = tool   # manual (or first tick): follow the tool; automatic: keep the latch
            x[3] = 1.0
        ds.get_mutable_vector(0).SetFromVector(x)
