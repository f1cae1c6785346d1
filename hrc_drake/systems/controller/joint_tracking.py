"""Joint-level tracking of the commanded state (q_c, q̇_c): the robot's inner control loop.

000 §3.1 (Fig. 1): the acceleration command is double integrated to q_c and "the robot
controller defines an inner control loop to track the commanded values ... d_c stands for the
inaccuracy of this inner loop, which is assumed to be bounded". 000 §4.2 (1st guideline) asks
for joint controllers whose bandwidth exceeds the SMC frequency f_SMC = 1/(2 T_s) (50 Hz at
T_s = 10 ms). This module builds that inner loop around the simulation plant (discrete, SAP,
1 ms) and reports d_c as "tracking_error".

Two inner loops are offered (``mode``):

* ``"pd"`` (default): the plant's own joint-actuator PD controllers, which SAP integrates
  *implicitly* (unconditionally stable even with stiff gains on the light wrist joints, like a
  stiff industrial position servo), plus the model feed-forward at the reference computed on
  the control plant (robot + tool) by Drake's InverseDynamics:
      u_ff = C(q_ref, q̇_ref) q̇_ref - τ_g(q_ref) - τ_app(q_ref, q̇_ref)   (gravity, Coriolis and
             the joint damping of the model; reference acceleration taken as 0)
      u = clamp(-Kp (q - q_ref) - Kd (q̇ - q̇_ref) + u_ff, ±effort limit)   (per joint, N·m)
  Kp, Kd in N·m/rad, N·m·s/rad (``pd_gains_for_bandwidth`` gives them for a bandwidth).
* ``"inverse_dynamics"``: Drake's InverseDynamicsController on the control plant,
      τ = M(q) (Kp (q_ref - q) + Kd (q̇_ref - q̇)) + C(q, q̇) q̇ - τ_g(q),
  Kp, Kd in 1/s², 1/s (computed explicitly once per plant step, so the bandwidth is limited by
  the 1 ms step to about 100 Hz; stiffness against hand/contact forces M(q) Kp). The plant's
  actuator PD gains of the robot instance are removed in this mode (see add_joint_tracking).

Why "pd" is the default (measured on the KR6 + sanding tool, 1 ms SAP plant, smooth 0.5 Hz joint
motion, then a 10 N push on the tool; tests/systems/controller/test_joint_tracking.py asserts the PD numbers):
at the same per-joint bandwidth both loops have the same stiffness (Kp_pd = M_ii ω² vs M Kp_id)
and both track to about 0.05 mrad at 50 Hz and 0.01 mrad at 100 Hz, with about 0.9 / 0.23 mrad
of wrist deflection under the push. But the explicit inverse-dynamics loop stops working above
about 100 Hz at a 1 ms step (at 150 Hz the error is already 1.6 mrad and grows), whereas the
implicit PD loop stays exact at 200 Hz and beyond (0.001 mrad free motion, 0.06 mrad under the
push), i.e. the stiff position-controlled industrial arm of 000, whose joint loops must be much
faster than f_SMC = 50 Hz (000 §4.2). The PD loop costs about 50 % more plant time (SAP solves
the PD terms with the contact problem). Its reference is taken one plant step ahead: without
that lookahead the same test gives 0.2-0.8 mrad instead of 0.001-0.01 mrad.

The command reference. The integrator holds (q_c, q̇_c) for the period T_s, where q_c is the
target for the *end* of the period (000 Table 1 lines 32-34: q_c = q_c,prev + q̇_c T_s is sent
"for next iteration"). With ``command_period`` = T_s the reference is the ramp that reaches it:
    q_ref(t) = q_c - q̇_c (t_end - t),  q̇_ref = q̇_c,   t_end = end of the current period,
which is continuous in time (it starts at q_c,prev) and consistent with q̇_c, like the
interpolation of a real robot controller. Timing at a tick instant t_k (measured, Drake 1.51):
the periodic publishes (loggers) at t_k see the plant state x(t_k) and the command issued at
t_{k-1}; the discrete plant then takes its step from t_k with that same command, *before* the
controllers' discrete updates at t_k, which therefore read the plant state x(t_k + dt). Hence
t_end(t_k) = t_k: at t_k the reference is the end point of the previous ramp. The PD reference
is taken one plant step ahead, because SAP's implicit PD compares the *end-of-step* position with
it. Without ``command_period`` the held q_c itself is the reference (staircase).

"tracking_error" = d_c = q_ref(t) - q(t): the commanded position for this instant minus the
measured one (at the ticks, where it is logged: q_c,prev - q).
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np
from numpy.typing import ArrayLike
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import JointIndex, ModelInstanceIndex, PdControllerGains
from pydrake.systems.controllers import InverseDynamics, InverseDynamicsController
from pydrake.systems.framework import BasicVector, Context, DiagramBuilder, LeafSystem
from pydrake.systems.primitives import ConstantVectorSource

PD = "pd"
INVERSE_DYNAMICS = "inverse_dynamics"
MODES = (PD, INVERSE_DYNAMICS)


class JointTrackingReference(LeafSystem):
    """Held command (q_c, q̇_c) -> joint-loop reference and tracking error d_c.

    Input ports: "desired_state" (2n: [q_c, q̇_c] from CommandIntegrator), "measured_state"
    (2n: [q, q̇] of the robot).
    Output ports: "reference_state" (2n: [q_ref(t + lookahead), q̇_c], for the joint loop; depends
    on "desired_state" and time only), "tracking_error" (n: q_ref(t) - q).
    """

    def __init__(self, n: int, command_period: float | None = None, lookahead: float = 0.0) -> None:
        """
        Args:
            n: number of joints.
            command_period: T_s of the integrator (periodic, offset 0) to interpolate the held
                command over its period; None = use the held q_c as is.
            lookahead: evaluate the ramp this much later (s) for "reference_state" (the plant's
                time step for SAP's implicit PD, 0 otherwise).
        """
        super().__init__()
        if command_period is not None and not command_period > 0.0:
            raise ValueError(f"command_period must be > 0, got {command_period}")
        if not lookahead >= 0.0:
            raise ValueError(f"lookahead must be >= 0, got {lookahead}")
        self._n = n
        self._T = None if command_period is None else float(command_period)
        self._lookahead = float(lookahead)
        self._desired = self.DeclareVectorInputPort("desired_state", 2 * n)
        self._measured = self.DeclareVectorInputPort("measured_state", 2 * n)
        desired_t = self.input_port_ticket(self._desired.get_index())
        self.DeclareVectorOutputPort("reference_state", 2 * n, self._calc_reference,
                                     {desired_t, self.time_ticket()})
        self.DeclareVectorOutputPort(
            "tracking_error", n, self._calc_error,
            {desired_t, self.input_port_ticket(self._measured.get_index()), self.time_ticket()})

    def _remaining(self, t: float) -> float:
        """t_end - t, with t_end the end of the command period containing t (t_end(t_k) = t_k)."""
        T = self._T
        k = math.ceil(t / T - 1e-9)
        return max(0.0, k * T - t)

    def reference_position(self, xd: np.ndarray, t: float, lookahead: float = 0.0) -> np.ndarray:
        n = self._n
        if self._T is None:
            return xd[:n]
        return xd[:n] - xd[n:] * (self._remaining(t) - lookahead)

    def _calc_reference(self, context: Context, output: BasicVector) -> None:
        xd = self._desired.Eval(context)
        n = self._n
        out = np.empty(2 * n)
        out[:n] = self.reference_position(xd, context.get_time(), self._lookahead)
        out[n:] = xd[n:]
        output.SetFromVector(out)

    def _calc_error(self, context: Context, output: BasicVector) -> None:
        xd = self._desired.Eval(context)
        x = self._measured.Eval(context)
        output.SetFromVector(self.reference_position(xd, context.get_time()) - x[: self._n])


def pd_gains_for_bandwidth(
    control_plant: MultibodyPlant,
    q: ArrayLike,
    bandwidth_hz: float,
    damping_ratio: float = 1.0,
) -> tuple[np.ndarray, np.ndarray]:
    """Per-joint PD gains (Kp N·m/rad, Kd N·m·s/rad) giving each joint, about the diagonal of the
    joint-space inertia M(q) of ``control_plant`` at ``q``, natural frequency ``bandwidth_hz`` and
    ``damping_ratio``: Kp_i = M_ii ω², Kd_i = 2 ζ M_ii ω."""
    ctx = control_plant.CreateDefaultContext()
    control_plant.SetPositions(ctx, np.asarray(q, dtype=float))
    m = np.diag(control_plant.CalcMassMatrix(ctx)).copy()
    w = 2.0 * math.pi * float(bandwidth_hz)
    return m * w * w, 2.0 * float(damping_ratio) * m * w


def add_joint_tracking(
    builder: DiagramBuilder,
    plant: MultibodyPlant,
    robot_instance: ModelInstanceIndex,
    control_plant: MultibodyPlant,
    kp: float | Sequence[float] | None,
    kd: float | Sequence[float] | None,
    mode: str = PD,
    command_period: float | None = None,
    name: str = "joint_tracking",
) -> JointTrackingReference:
    """Add the joint-level tracking loop of ``robot_instance`` to ``builder`` and wire it to
    ``plant``; return the `JointTrackingReference` whose input "desired_state" the caller connects
    (CommandIntegrator "desired_state") and whose output "tracking_error" is d_c.

    Args:
        builder: the diagram builder holding ``plant``.
        plant: the simulation plant (finalized, discrete; SAP for mode "pd").
        robot_instance: the robot's model instance in ``plant`` (its joints in the same order as
            the velocities of ``control_plant``; checked by name).
        control_plant: robot + tool (finalized) for gravity compensation / inverse dynamics.
        kp, kd: scalar or (n,) gains; units depend on ``mode`` (see module docstring). In mode
            "pd", None keeps the actuators' gains from the model file.
        mode: "pd" or "inverse_dynamics".
        command_period: the integrator's T_s to interpolate the held command (recommended);
            None = staircase reference.
        name: base name of the added systems.
    """
    if mode not in MODES:
        raise ValueError(f"mode must be one of {MODES}, got {mode!r}")
    n = control_plant.num_velocities()
    _check_layout(plant, robot_instance, control_plant)
    lookahead = plant.time_step() if mode == PD else 0.0
    ref = builder.AddNamedSystem(name, JointTrackingReference(n, command_period, lookahead))
    state_port = plant.get_state_output_port(robot_instance)
    builder.Connect(state_port, ref.GetInputPort("measured_state"))
    if mode == PD:
        if plant.time_step() <= 0.0:
            raise ValueError("mode 'pd' needs a discrete plant (PD actuators are a discrete feature)")
        actuators = [plant.get_joint_actuator(i) for i in plant.GetJointActuatorIndices(robot_instance)]
        if kp is not None or kd is not None:
            if kp is None or kd is None:
                raise ValueError("give both kp and kd (or neither, to keep the model's gains)")
            kp_v, kd_v = _gains(kp, n, "kp"), _gains(kd, n, "kd")
            for a, p, d in zip(actuators, kp_v, kd_v):
                a.set_controller_gains(PdControllerGains(p=float(p), d=float(d)))
        missing = [a.name() for a in actuators if not a.has_controller()]
        if missing:
            raise ValueError(f"mode 'pd': actuators without PD gains: {missing}")
        builder.Connect(ref.GetOutputPort("reference_state"),
                        plant.get_desired_state_input_port(robot_instance))
        # Model feed-forward at the reference (no feedthrough from the measured state):
        # u_ff = C(q_ref, q̇_ref) q̇_ref - τ_g(q_ref) - τ_damping(q̇_ref), reference acceleration 0.
        feedforward = builder.AddNamedSystem(
            f"{name}_feedforward",
            InverseDynamics(control_plant, InverseDynamics.InverseDynamicsMode.kInverseDynamics))
        zero_acc = builder.AddNamedSystem(f"{name}_zero_acceleration", ConstantVectorSource(np.zeros(n)))
        builder.Connect(ref.GetOutputPort("reference_state"), feedforward.get_input_port_estimated_state())
        builder.Connect(zero_acc.get_output_port(), feedforward.get_input_port_desired_acceleration())
        builder.Connect(feedforward.get_output_port_generalized_force(),
                        plant.get_actuation_input_port(robot_instance))
    else:
        if kp is None or kd is None:
            raise ValueError("mode 'inverse_dynamics' needs kp and kd (1/s², 1/s)")
        # The plant's PD actuators must be off: with PD gains declared (even disarmed by an
        # unconnected desired-state port) the plant did not apply the actuation input in a
        # test (Drake 1.51, SAP), so the gains are removed.
        for i in plant.GetJointActuatorIndices(robot_instance):
            plant.get_joint_actuator(i).set_controller_gains(PdControllerGains(p=0.0, d=0.0))
        idc = builder.AddNamedSystem(
            f"{name}_inverse_dynamics",
            InverseDynamicsController(control_plant, _gains(kp, n, "kp"), np.zeros(n),
                                      _gains(kd, n, "kd"), False))
        builder.Connect(state_port, idc.get_input_port_estimated_state())
        builder.Connect(ref.GetOutputPort("reference_state"), idc.get_input_port_desired_state())
        builder.Connect(idc.get_output_port_control(), plant.get_actuation_input_port(robot_instance))
    return ref


def _gains(v: float | Sequence[float], n: int, name: str) -> np.ndarray:
    a = np.broadcast_to(np.asarray(v, dtype=float), (n,)).copy()
    if not (np.isfinite(a).all() and np.all(a >= 0.0)):
        raise ValueError(f"{name} must be finite and >= 0, got {v!r}")
    return a


def _check_layout(plant: MultibodyPlant, instance: ModelInstanceIndex,
                  control_plant: MultibodyPlant) -> None:
    """The robot instance's velocities, its actuators and the control plant's velocities must be
    the same joints in the same order (the ports are wired without permutation)."""
    n = control_plant.num_velocities()
    if plant.num_velocities(instance) != n:
        raise ValueError(f"robot instance has {plant.num_velocities(instance)} velocities, "
                         f"control plant {n}")

    def names_by_velocity(p: MultibodyPlant, inst: ModelInstanceIndex | None) -> list[str]:
        joints = (p.GetJointIndices(inst) if inst is not None
                  else [JointIndex(i) for i in range(p.num_joints())])
        moving = [p.get_joint(ji) for ji in joints]
        moving = [j for j in moving if j.num_velocities() > 0]
        return [j.name() for j in sorted(moving, key=lambda j: j.velocity_start())]

    robot_names = names_by_velocity(plant, instance)
    ctrl_names = names_by_velocity(control_plant, None)
    if robot_names != ctrl_names:
        raise ValueError(f"joint order differs: plant {robot_names} vs control plant {ctrl_names}")
    act_joints = [plant.get_joint_actuator(i).joint().name()
                  for i in plant.GetJointActuatorIndices(instance)]
    if act_joints != robot_names:
        raise ValueError(f"actuator order {act_joints} differs from joint order {robot_names}")
