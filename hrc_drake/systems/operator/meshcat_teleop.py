"""MeshcatTeleop: the operator's teleoperation references of 003_add137451ab957de.txt §6.1 ("an
XBox controller allows the user to teleoperate both robot arms simultaneously") taken live from
the browser: a gamepad through Drake Meshcat's gamepad support, or the keyboard through Meshcat
buttons bound to keys.

Outputs "wr_p_ref" (6: the WR pose reference [x y z α β γ], m and rad, started at the WR's start
pose) and "str_p_ref" (2: the STR tool reference in the board frame, m, started at 0). Both are
discrete state updated every `period` s (the references are integrated: the stick or a key sets
a velocity, as with the paper's controller).

Gamepad (Meshcat's standard mapping of an Xbox pad; dead zone 0.1):
    left stick            WR x, y                (at wr_speed m/s full deflection)
    LB / RB (buttons 4/5) WR z down / up
    A held (button 0)     left stick turns the WR instead: roll, pitch (wr_rate rad/s)
    LT / RT (buttons 6/7) WR yaw − / +
    right stick           STR x, y on the board  (str_speed m/s)
Keys (each key press, auto-repeated while held, steps the reference by key_step m or
key_step_angle rad; the Meshcat page lists them as buttons):
    W / S  WR +x / −x     A / D  WR +y / −y      R / F  WR +z / −z
    U / J  WR roll ±      I / K  WR pitch ±      O / L  WR yaw ±
    ArrowUp / ArrowDown   STR +x / −x            ArrowLeft / ArrowRight  STR +y / −y
The limits of the WR and STR Level 1-2 and the levels' reference limiters hold whatever is
commanded (hrc_drake/levels/pose_teleoperation.py, surface_teleoperation.py).
"""

from __future__ import annotations

import numpy as np
from pydrake.geometry import Meshcat
from pydrake.systems.framework import Context, DiscreteValues, LeafSystem

MODES = ("gamepad", "keys")
#: (button label, key code, reference index 0-7 (WR 0-5, STR 6-7), direction)
KEYS = (
    ("WR +x (W)", "KeyW", 0, 1), ("WR -x (S)", "KeyS", 0, -1), ("WR +y (A)", "KeyA", 1, 1),
    ("WR -y (D)", "KeyD", 1, -1), ("WR +z (R)", "KeyR", 2, 1), ("WR -z (F)", "KeyF", 2, -1),
    ("WR roll + (U)", "KeyU", 3, 1), ("WR roll - (J)", "KeyJ", 3, -1), ("WR pitch + (I)", "KeyI", 4, 1),
    ("WR pitch - (K)", "KeyK", 4, -1), ("WR yaw + (O)", "KeyO", 5, 1), ("WR yaw - (L)", "KeyL", 5, -1),
    ("STR +x (ArrowUp)", "ArrowUp", 6, 1), ("STR -x (ArrowDown)", "ArrowDown", 6, -1),
    ("STR +y (ArrowLeft)", "ArrowLeft", 7, 1), ("STR -y (ArrowRight)", "ArrowRight", 7, -1),
)
GAMEPAD_HELP = ("gamepad: left stick = WR x/y; LB/RB = WR z; A + left stick = WR roll/pitch; "
                "LT/RT = WR yaw; right stick = STR x/y on the board")
DEAD_ZONE = 0.1


def mapping_text(mode: str) -> str:
    """The mapping, as printed to the terminal."""
    if mode == "gamepad":
        return GAMEPAD_HELP
    return "keys: " + "; ".join(label for label, _, _, _ in KEYS)


def _dead(x: float) -> float:
    return 0.0 if abs(x) < DEAD_ZONE else float(x)


class MeshcatTeleop(LeafSystem):
    """The live teleoperation source of the module docstring.

    Args: meshcat; mode ("gamepad" | "keys"); p_w0 (6) the WR start pose; period (s);
    wr_speed (m/s), wr_rate (rad/s), str_speed (m/s) at full stick; key_step (m) and
    key_step_angle (rad) per key press.
    """

    def __init__(self, meshcat: Meshcat, mode: str, p_w0: np.ndarray, period: float = 0.02,
                 wr_speed: float = 0.05, wr_rate: float = 0.2, str_speed: float = 0.05,
                 key_step: float = 0.005, key_step_angle: float = np.radians(1.0)) -> None:
        super().__init__()
        if mode not in MODES:
            raise ValueError(f"teleop mode must be one of {MODES} (got {mode!r})")
        self._mc, self._mode, self._T = meshcat, mode, float(period)
        self._speeds = (float(wr_speed), float(wr_rate), float(str_speed))
        self._steps = np.array([key_step] * 3 + [key_step_angle] * 3 + [key_step] * 2, float)
        x0 = np.concatenate([np.asarray(p_w0, float).reshape(6), np.zeros(2), np.zeros(len(KEYS))])
        self._x = self.DeclareDiscreteState(x0)
        self.DeclarePeriodicDiscreteUpdateEvent(self._T, 0.0, self._update)
        self.DeclareVectorOutputPort("wr_p_ref", 6, lambda c, o: o.SetFromVector(
            c.get_discrete_state(self._x).get_value()[:6]), {self.xd_ticket()})
        self.DeclareVectorOutputPort("str_p_ref", 2, lambda c, o: o.SetFromVector(
            c.get_discrete_state(self._x).get_value()[6:8]), {self.xd_ticket()})
        if mode == "keys":
            for label, code, _, _ in KEYS:
                meshcat.AddButton(label, code)
        else:
            meshcat.AddButton(GAMEPAD_HELP)

    def _update(self, context: Context, discrete_state: DiscreteValues) -> None:
        x = context.get_discrete_state(self._x).get_value().copy()
        ref, clicks = x[:8], x[8:]
        if self._mode == "keys":
            for i, (label, _, k, sign) in enumerate(KEYS):
                n = self._mc.GetButtonClicks(label)
                ref[k] += sign * (n - clicks[i]) * self._steps[k]
                clicks[i] = n
        else:
            pad = self._mc.GetGamepad()
            if pad.index is not None and len(pad.axes) >= 4:
                ax = [_dead(a) for a in pad.axes[:4]]
                btn = list(pad.button_values) + [0.0] * 8
                v_lin, v_ang, v_str = self._speeds
                dt = self._T
                if btn[0] > 0.5:              # A held: the left stick turns the board
                    ref[3] += -ax[1] * v_ang * dt
                    ref[4] += ax[0] * v_ang * dt
                else:
                    ref[0] += -ax[1] * v_lin * dt
                    ref[1] += -ax[0] * v_lin * dt
                ref[2] += (btn[5] - btn[4]) * v_lin * dt
                ref[5] += (btn[7] - btn[6]) * v_ang * dt
                ref[6] += -ax[3] * v_str * dt
                ref[7] += -ax[2] * v_str * dt
        discrete_state.get_mutable_vector(self._x).SetFromVector(np.concatenate([ref, clicks]))
