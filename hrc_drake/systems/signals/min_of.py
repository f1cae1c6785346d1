"""MinOf: the element-wise minimum of k scalar signals (combined validity flags)."""

from __future__ import annotations

import math

from pydrake.systems.framework import BasicVector, Context, LeafSystem


class MinOf(LeafSystem):
    """Inputs "u0" .. "u{k-1}" (1 each); output "y" (1): their minimum, 0 if any is NaN."""

    def __init__(self, k: int) -> None:
        super().__init__()
        self._ins = [self.DeclareVectorInputPort(f"u{i}", 1) for i in range(k)]
        self.DeclareVectorOutputPort("y", 1, self._calc)

    def _calc(self, context: Context, out: BasicVector) -> None:
        vals = [float(p.Eval(context)[0]) for p in self._ins]
        out.SetFromVector([0.0 if any(not math.isfinite(v) for v in vals) else min(vals)])
