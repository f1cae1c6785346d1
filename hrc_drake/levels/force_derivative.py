"""The force derivatives of 001_920554ab7f6b80e6.txt Table lines 4-5 (and 003_add137451ab957de.txt
Table 2 line 8), shared by the force levels:

    ticks = 1:  Ḟ_k = (F_k − F_k−1)/T_s                  (the papers' backward difference)
    ticks = 2:  Ḟ_k = (F_k − F_k−2)/(2 T_s)              (the mean of the last two differences)

held in the level's discrete state [F_k−1 (6), count, F_k−2 (6)] (count: samples held, 0-2).

Why two ticks (this project's option, not in 001's Table; 003 §5 footnote 4: a derivative taken
over a longer period, "approximately equivalent to use a larger sampling period"): with the sign
law, a force row locks into a two-tick cycle, the command flipping every tick. F then zigzags by
some A around a mean m, the one-tick difference turns the zigzag into ±2 A K/T_s of φ = σ + K Ḟ,
and as long as |m| < A (1 + 2 K/T_s), sign(φ) alternates whatever m is: the law no longer sees
the mean of σ, which drifts with any disturbance (the guided cell, K_1/T_s = 7.5: F_z 2.5 N off
its reference while φ alternated −2.5 N / +5 N; the bimanual STR, K_s2/T_s = 150: torques held
one sign for 19 s). A two-tick difference cancels the two-tick zigzag exactly, so φ = m ± A and
the mean is seen again once |m| > A. It is blind to a four-tick cycle in the same way (the
bimanual STR's torque rows fall into one, docs/two_tick_cycle.md), so it is a per-cell choice.

A restart (the first sample, or the first after a non-finite reading) gives Ḟ = 0, and the next
tick the one-tick difference, so a gap in the sensor data never becomes a derivative spike.
"""

from __future__ import annotations

import numpy as np

STATE_SIZE = 13   # [F_prev (6), count, F_prev2 (6)]
#: the allowed derivative windows (ticks)
WINDOWS: tuple[int, ...] = (1, 2)


def initial_state() -> np.ndarray:
    """No previous sample: also the state after an unusable reading (the differences restart)."""
    return np.zeros(STATE_SIZE)


def with_previous(F_prev: np.ndarray) -> np.ndarray:
    """The state holding one previous sample F_prev (the next Ḟ is the one-tick difference)."""
    F_prev = np.asarray(F_prev, dtype=float)
    return np.concatenate([F_prev, [1.0], F_prev])


def check_window(ticks: int) -> int:
    """ticks as an int in WINDOWS, or ValueError naming it."""
    if ticks not in WINDOWS:
        raise ValueError(f"derivative_ticks must be one of {WINDOWS}, got {ticks!r}")
    return int(ticks)


def force_rate(F: np.ndarray, x: np.ndarray, T_s: float, ticks: int = 1) -> tuple[np.ndarray, np.ndarray]:
    """(Ḟ (6), next state) from the reading F (6) and the state x (STATE_SIZE) held since the
    last tick."""
    F = np.asarray(F, dtype=float)
    c = float(x[6])
    if c < 0.5:
        Fd = np.zeros(6)
    elif ticks == 1 or c < 1.5:
        Fd = (F - x[:6]) / T_s
    else:
        Fd = (F - x[7:13]) / (2.0 * T_s)
    return Fd, np.concatenate([F, [min(c + 1.0, 2.0)], x[:6]])
