"""MeshcatHand: the operator's hand on the tool, taken live from the browser (the person of
000_a0458bdf489b65e5.txt §5.3 and 001_920554ab7f6b80e6.txt §7.3, who pushes the tool by its
handle, played by whoever has the Meshcat page open).

A drop-in replacement of the scripted HandModel (hrc_drake/systems/operator/hand_model.py): the
same outputs ("applied_forces", "F_hand_W", "hand_target_W", "attached"; input "body_poses": a
push needs the grip frame's axes, not its velocity), so the cell, its sensors and its logs do not
change. The force
is applied at the grip frame G as an ExternallyAppliedSpatialForce; the guidance sensor measures
it physically, as it measures the scripted hand.

Keys (Meshcat buttons bound to keys; the page lists them):
    W / S   push along the grip frame's +x / −x      A / D   along +y / −y
    E / Q   push along the tool axis +z / −z (+z: from the flange towards the pad)
    C / Z   turn the tool about its axis + / −   (torque)
    G       place / remove the weight of 000 §5.3's first experiment (weight_mass kg)
    H       hand over: let go of the tool (a cell with an automatic cycle then runs it, 000
            §3.4.2); any push key takes the tool back
Sliders: "hand force (N)" (keys [ and ]) and "hand torque (N m)": the magnitude of a push.

Held = pushed. A browser repeats keydown events while a key is held (after its auto-repeat delay,
about 0.25-0.66 s); Meshcat counts each as a click. A key therefore pushes from its first click
until `hold` s after its last one (default 0.7 s, longer than the usual auto-repeat delays), so
holding a key is one continuous push and releasing it ends the push within `hold` s. Keys held
together add their directions (the sum is normalised: the push has the slider's magnitude).
The force a person builds up is not a step: the commanded push is followed by a first-order lag
of time constant `rise_time` (0.15 s, as HandParameters.release_time).

Discrete state (updated every `period` s): see _Layout.
"""

from __future__ import annotations

import math

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.geometry import Meshcat
from pydrake.math import RigidTransform
from pydrake.multibody.plant import ExternallyAppliedSpatialForce, MultibodyPlant
from pydrake.multibody.tree import Frame
from pydrake.systems.framework import BasicVector, Context, DiscreteValues, LeafSystem

from hrc_drake.systems.operator.hand_model import GRAVITY, force_at

#: (button label, key code, grip-frame axis 0-2 for a force / 3 for the torque, sign)
PUSH_KEYS = (
    ("push +x (W)", "KeyW", 0, 1.0), ("push -x (S)", "KeyS", 0, -1.0),
    ("push +y (A)", "KeyA", 1, 1.0), ("push -y (D)", "KeyD", 1, -1.0),
    ("push +z, towards the pad (E)", "KeyE", 2, 1.0), ("push -z, back (Q)", "KeyQ", 2, -1.0),
    ("turn + about the tool axis (C)", "KeyC", 3, 1.0), ("turn - about the tool axis (Z)", "KeyZ", 3, -1.0),
)
WEIGHT_BUTTON = ("place / remove the weight (G)", "KeyG")
HANDOVER_BUTTON = ("hand over: let go (H)", "KeyH")
FORCE_SLIDER = "hand force (N)"
TORQUE_SLIDER = "hand torque (N m)"


class _Layout:
    """Indices of the discrete state."""

    N = len(PUSH_KEYS)
    UNTIL = slice(0, N)              # time until which each push key is held (s)
    CLICKS = slice(N, 2 * N)         # clicks of each push key counted so far
    WEIGHT_ON, WEIGHT_CLICKS = 2 * N, 2 * N + 1
    RELEASED, RELEASE_CLICKS = 2 * N + 2, 2 * N + 3
    F = slice(2 * N + 4, 2 * N + 7)  # the hand's force, world frame (N), after the lag
    TAU = slice(2 * N + 7, 2 * N + 10)
    SIZE = 2 * N + 10


def mapping_text() -> str:
    """The key map, as printed to the terminal."""
    keys = "; ".join(label for label, _, _, _ in PUSH_KEYS)
    return (f"hand keys: {keys}; {WEIGHT_BUTTON[0]}; {HANDOVER_BUTTON[0]}; "
            f"sliders '{FORCE_SLIDER}' ([ / ]) and '{TORQUE_SLIDER}'")


class MeshcatHand(LeafSystem):
    """The live hand of the module docstring.

    Args: plant (finalized); grip_frame (where the hand pushes and weights rest); meshcat;
    force (N) and torque (N m): the sliders' start values; max_force, max_torque: the sliders'
    ranges (a person's one-hand push, HandParameters.max_force); weight_mass (kg); hold, rise_time,
    period (s).
    """

    def __init__(self, plant: MultibodyPlant, grip_frame: Frame, meshcat: Meshcat,
                 force: float = 15.0, torque: float = 0.5, max_force: float = 50.0,
                 max_torque: float = 5.0, weight_mass: float = 0.175, hold: float = 0.7,
                 rise_time: float = 0.15, period: float = 0.01) -> None:
        super().__init__()
        for name, v in (("force", force), ("torque", torque), ("weight_mass", weight_mass)):
            if not (math.isfinite(v) and v >= 0):
                raise ValueError(f"MeshcatHand {name}: must be finite and >= 0 (got {v})")
        for name, v in (("max_force", max_force), ("max_torque", max_torque), ("hold", hold),
                        ("rise_time", rise_time), ("period", period)):
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"MeshcatHand {name}: must be > 0 (got {v})")
        self._mc = meshcat
        self._T, self._hold, self._mass = float(period), float(hold), float(weight_mass)
        self._lag = 1.0 - math.exp(-period / rise_time)
        body = grip_frame.body()
        self._body_index = body.index()
        self._body_i = int(self._body_index)
        X_BG = grip_frame.GetFixedPoseInBodyFrame()
        self._p_BG = X_BG.translation().copy()
        self._R_BG = X_BG.rotation()
        self._poses = self.DeclareAbstractInputPort("body_poses", AbstractValue.Make([RigidTransform()]))
        self._x = self.DeclareDiscreteState(_Layout.SIZE)
        self.DeclarePeriodicDiscreteUpdateEvent(self._T, 0.0, self._update)
        self.DeclareAbstractOutputPort(
            "applied_forces", lambda: AbstractValue.Make([ExternallyAppliedSpatialForce()]),
            self._calc_forces, {self.xd_ticket()})
        self.DeclareVectorOutputPort("F_hand_W", 6, self._calc_wrench, {self.xd_ticket()})
        self.DeclareVectorOutputPort("hand_target_W", 3, self._calc_target, {self.all_input_ports_ticket()})
        self.DeclareVectorOutputPort("attached", 1, self._calc_attached, {self.xd_ticket()})
        for label, code, _, _ in PUSH_KEYS:
            meshcat.AddButton(label, code)
        meshcat.AddButton(*WEIGHT_BUTTON)
        meshcat.AddButton(*HANDOVER_BUTTON)
        meshcat.AddSlider(FORCE_SLIDER, 0.0, float(max_force), 1.0, float(min(force, max_force)),
                          "BracketLeft", "BracketRight")
        meshcat.AddSlider(TORQUE_SLIDER, 0.0, float(max_torque), 0.1, float(min(torque, max_torque)))

    # ----------------------------------------------------------------- helpers
    def _grip(self, context: Context) -> tuple[np.ndarray, np.ndarray]:
        """p_WG and R_WG (3x3) of the grip frame."""
        X_WB: RigidTransform = self._poses.Eval(context)[self._body_i]
        R_WB = X_WB.rotation()
        p_WG = X_WB.translation() + R_WB.multiply(self._p_BG)
        return p_WG, R_WB.multiply(self._R_BG).matrix()

    def _update(self, context: Context, discrete_state: DiscreteValues) -> None:
        x = np.array(context.get_discrete_state(self._x).get_value())
        t = context.get_time()
        until, clicks = x[_Layout.UNTIL], x[_Layout.CLICKS]
        for i, (label, _, _, _) in enumerate(PUSH_KEYS):
            n = self._mc.GetButtonClicks(label)
            if n > clicks[i]:
                until[i] = t + self._hold
                x[_Layout.RELEASED] = 0.0
            clicks[i] = n
        n = self._mc.GetButtonClicks(WEIGHT_BUTTON[0])
        if (n - x[_Layout.WEIGHT_CLICKS]) % 2 == 1:
            x[_Layout.WEIGHT_ON] = 1.0 - x[_Layout.WEIGHT_ON]
        x[_Layout.WEIGHT_CLICKS] = n
        n = self._mc.GetButtonClicks(HANDOVER_BUTTON[0])
        if n > x[_Layout.RELEASE_CLICKS]:
            x[_Layout.RELEASED] = 1.0
            until[:] = 0.0
        x[_Layout.RELEASE_CLICKS] = n
        direction, turn = np.zeros(3), 0.0
        for i, (_, _, axis, sign) in enumerate(PUSH_KEYS):
            if t < until[i]:
                if axis < 3:
                    direction[axis] += sign
                else:
                    turn += sign
        _, R_WG = self._grip(context)
        f_cmd, tau_cmd = np.zeros(3), np.zeros(3)
        nd = float(np.linalg.norm(direction))
        if nd > 0:
            f_cmd = self._slider(FORCE_SLIDER) * (R_WG @ (direction / nd))
        if turn != 0.0:
            tau_cmd = self._slider(TORQUE_SLIDER) * np.sign(turn) * R_WG[:, 2]
        x[_Layout.F] += self._lag * (f_cmd - x[_Layout.F])
        x[_Layout.TAU] += self._lag * (tau_cmd - x[_Layout.TAU])
        discrete_state.get_mutable_vector(self._x).SetFromVector(x)

    def _slider(self, name: str) -> float:
        v = float(self._mc.GetSliderValue(name))
        return v if math.isfinite(v) and v > 0 else 0.0

    def _wrench(self, context: Context) -> tuple[np.ndarray, np.ndarray]:
        x = context.get_discrete_state(self._x).get_value()
        f = np.array(x[_Layout.F])
        if x[_Layout.WEIGHT_ON] > 0.5:
            f[2] -= self._mass * GRAVITY
        return f, np.array(x[_Layout.TAU])

    # ----------------------------------------------------------------- outputs
    def _calc_forces(self, context: Context, out: AbstractValue) -> None:
        f, tau = self._wrench(context)
        out.set_value([force_at(self._body_index, self._p_BG, f, tau)])

    def _calc_wrench(self, context: Context, out: BasicVector) -> None:
        f, tau = self._wrench(context)
        out.SetFromVector(np.concatenate([f, tau]))

    def _calc_target(self, context: Context, out: BasicVector) -> None:
        out.SetFromVector(self._grip(context)[0])

    def _calc_attached(self, context: Context, out: BasicVector) -> None:
        x = context.get_discrete_state(self._x).get_value()
        pushing = np.linalg.norm(x[_Layout.F]) > 0.5 or np.linalg.norm(x[_Layout.TAU]) > 0.05
        out.SetFromVector([1.0 if pushing and x[_Layout.RELEASED] < 0.5 else 0.0])


def add_meshcat_hand(builder, plant: MultibodyPlant, grip_frame: Frame, meshcat: Meshcat,
                     name: str = "operator_hand", **kwargs) -> MeshcatHand:
    """Adds a MeshcatHand on `grip_frame`, wired to `plant` as add_hand wires the scripted hand."""
    hand = builder.AddNamedSystem(name, MeshcatHand(plant, grip_frame, meshcat, **kwargs))
    builder.Connect(plant.get_body_poses_output_port(), hand.GetInputPort("body_poses"))
    builder.Connect(hand.GetOutputPort("applied_forces"), plant.get_applied_spatial_force_input_port())
    return hand
