"""Number formatting of the generated files (hrc_drake/modelgen/urdf.py)."""

from __future__ import annotations

import pytest

from hrc_drake.modelgen.model import Computed
from hrc_drake.modelgen.urdf import fmt


def test_number_formatting():
    assert fmt(0.4) == "0.4" and fmt(0) == "0" and fmt(-0.0) == "0" and fmt(160.0) == "160"
    assert fmt(1.5707963267948966) == "1.5707963267948966"  # data values round-trip exactly
    assert float(fmt(Computed(0.1 + 0.2))) == pytest.approx(0.3, abs=1e-12)
    assert fmt(Computed(0.1 + 0.2)) == "0.3"  # computed values: 10 significant digits
    with pytest.raises(ValueError):
        fmt(float("nan"))
