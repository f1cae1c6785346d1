"""The force derivatives of 001_920554ab7f6b80e6.txt Table lines 4-5, shared by Levels 1 and 2:
Ḟ = (F − F_prev)/T_s, with F_prev held in the level's discrete state [F_prev (6), count].

A restart (the first sample, or the first after a non-finite reading) gives Ḟ = 0, so a gap in
the sensor data never becomes a derivative spike.
"""

from __future__ import annotations

import numpy as np

STATE_SIZE = 7   # [F_prev (6), count]


def initial_state() -> np.ndarray:
    """No previous sample: also the state after an unusable reading (the differences restart)."""
    return np.zeros(STATE_SIZE)


def force_rate(F: np.ndarray, x: np.ndarray, T_s: float) -> tuple[np.ndarray, np.ndarray]:
    """(Ḟ (6), next state) from the reading F (6) and the state x held since the last tick."""
    if x[6] < 0.5:
        Fd = np.zeros(6)
    else:
        Fd = (F - x[:6]) / T_s
    return Fd, np.concatenate([F, [1.0]])
