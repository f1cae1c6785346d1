"""Common frame of a priority level: what every level system of a cell declares the same way.

000_a0458bdf489b65e5.txt §2.3, §3 and Table 1; 001_920554ab7f6b80e6.txt §2: level k of the
task-priority controller outputs one acceleration equality A_k q̈_c = b_k (000 Eq 4, 001 Eq 5),
computed from the robot kinematics (000 Eqs 1-3) and the level's own inputs, at the controller
period T_s (s). The solver (hrc_drake/systems/controller/task_priority_solver.py) stacks them.

`PriorityLevel` (a Drake LeafSystem) declares, for every level:
- the input "kinematics" (abstract `Kinematics`, input port 0);
- the output "task" (abstract `TaskEquation`, output port 0), a "hold" output (1: 1 while the
  holding equation of hrc_drake/levels/hold.py is output) and the level's other vector outputs,
  in the order the level lists them;
- one cache entry holding the level's `LevelResult`, computed by the level's `calc_result` from
  all inputs (and the discrete state, when there is one); every output above reads it, so the
  law is evaluated once per input/state change;
- optionally a discrete state (initial value x0) updated at t = k T_s with the result's x_next:
  the "…,prev = …" lines of 000 Table 1 (e.g. lines 35-38). Outputs are computed from the
  inputs and the state held since the last tick, i.e. the quantities of Table 1 at the tick
  where the command integrator samples them. A level without state (x0 = None) has no event;
  T_s may still be given for the level's law (e.g. a one-tick prediction).

A level subclass holds only its law: it declares its inputs (`declare_input`), its parameters,
its state layout (x0), its outputs (`declare_outputs`) and `calc_result(context)`, which returns
the TaskEquation (any number of rows, n columns), the hold flag, the output values and x_next.

Also here: the backward differences of 000 Table 1 lines 8-11, shared by the tracking levels.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np
from numpy.typing import ArrayLike
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import (BasicVector, Context, DiscreteValues, InputPort,
                                       LeafSystem, OutputPort, ValueProducer)

from hrc_drake.levels.hold import DEFAULT_HOLD_GAIN, hold_equation
from hrc_drake.systems.controller.types import Kinematics, TaskEquation


def wrap_angle(a: ArrayLike) -> np.ndarray:
    """Angles (rad) wrapped to (−π, π]."""
    x = np.asarray(a, dtype=float)
    return np.pi - np.mod(np.pi - x, 2.0 * np.pi)


def backward_differences(x: np.ndarray, x_prev: np.ndarray, xd_prev: np.ndarray, count: int,
                         T_s: float, angular: ArrayLike | None = None
                         ) -> tuple[np.ndarray, np.ndarray]:
    """(ẋ, ẍ) by the backward differences of 000 Table 1 lines 8-11, period T_s (s).

    `count` is the number of previous valid samples held in (x_prev, xd_prev) (0, 1 or ≥ 2);
    missing history gives zero derivatives (a restart never turns into a derivative spike).
    `angular` marks the components whose difference is wrapped to (−π, π].
    """
    zero = np.zeros_like(x)
    if count <= 0:
        return zero, zero
    dx = x - x_prev
    if angular is not None:
        mask = np.asarray(angular, dtype=bool)
        dx = np.where(mask, wrap_angle(dx), dx)
    xd = dx / T_s
    if count == 1:
        return xd, zero
    return xd, (xd - xd_prev) / T_s


@dataclass
class LevelResult:
    """What a level computes once per input/state change (the cache entry of `PriorityLevel`).

    task: A q̈_c = b of the level. hold: 1.0 while `task` is the holding equation, else 0.0.
    outputs: values of the level's vector outputs by port name. x_next: the discrete state
    written at the next tick (None for a stateless level).
    """

    task: TaskEquation
    hold: float = 0.0
    outputs: dict[str, ArrayLike] = field(default_factory=dict)
    x_next: np.ndarray | None = None


class PriorityLevel(LeafSystem):
    """Base of a priority level (module docstring). Subclasses implement `calc_result`.

    Args:
        n: number of joints (columns of A).
        name: the TaskEquation's name (also that of the holding equation and the cache entry).
        hold_gain: K_hold of the holding equation (1/s), hrc_drake/levels/hold.py.
        T_s: controller period (s), > 0; required with a state.
        x0: initial discrete state (the level's state layout); None: stateless level.
    """

    def __init__(self, n: int, name: str, hold_gain: float = DEFAULT_HOLD_GAIN,
                 T_s: float | None = None, x0: ArrayLike | None = None) -> None:
        super().__init__()
        if T_s is not None and not (np.isfinite(T_s) and T_s > 0.0):
            raise ValueError(f"T_s must be > 0, got {T_s!r}")
        if x0 is not None and T_s is None:
            raise ValueError("a level with a discrete state needs T_s")
        self.n = int(n)
        self.task_name = name
        self.hold_gain = float(hold_gain)
        self.T_s = None if T_s is None else float(T_s)
        self.kinematics_port = self.declare_input("kinematics", Kinematics.empty(self.n))
        tickets = {self.all_input_ports_ticket()}
        self._state = None
        if x0 is not None:
            self._state = self.DeclareDiscreteState(np.asarray(x0, dtype=float))
            self.DeclarePeriodicDiscreteUpdateEvent(self.T_s, 0.0, self._update)
            tickets.add(self.xd_ticket())
        self._cache = self.DeclareCacheEntry(
            name, ValueProducer(allocate=lambda: AbstractValue.Make(object()),
                                calc=lambda c, v: v.set_value(self.calc_result(c))),
            tickets)
        self.DeclareAbstractOutputPort(
            "task", lambda: AbstractValue.Make(TaskEquation.empty(self.n)),
            lambda c, out: out.set_value(self.eval_result(c).task), {self._cache.ticket()})

    # --- for subclasses -------------------------------------------------------------------
    def declare_input(self, name: str, model: int | object) -> InputPort:
        """Vector input of size `model` (int), or abstract input with model value `model`."""
        if isinstance(model, (int, np.integer)):
            return self.DeclareVectorInputPort(name, model)
        return self.DeclareAbstractInputPort(name, AbstractValue.Make(model))

    def declare_outputs(self, *outputs: str | tuple[str, int]) -> list[OutputPort]:
        """Vector outputs (name, size) reading LevelResult.outputs[name], in this order after
        "task"; "hold" (size 1, LevelResult.hold) is placed where listed, else last."""
        specs = [(o, 1) if isinstance(o, str) else o for o in outputs]
        if "hold" not in [s[0] for s in specs]:
            specs.append(("hold", 1))
        return [self.DeclareVectorOutputPort(name, size, self._output_calc(name),
                                             {self._cache.ticket()}) for name, size in specs]

    def calc_result(self, context: Context) -> LevelResult:
        """The level's law: TaskEquation, hold flag, outputs and x_next from `context`."""
        raise NotImplementedError

    def hold_result(self, kin: Kinematics, x_next: np.ndarray | None = None,
                    **outputs: ArrayLike) -> LevelResult:
        """The holding equation (hrc_drake/levels/hold.py), flagged on "hold"."""
        return LevelResult(hold_equation(kin, self.n, self.hold_gain, name=self.task_name),
                           1.0, outputs, x_next)

    def state(self, context: Context) -> np.ndarray:
        """Copy of the discrete state held since the last tick."""
        return context.get_discrete_state(self._state).CopyToVector()

    def eval_result(self, context: Context) -> LevelResult:
        """The cached LevelResult of `context`."""
        return self._cache.Eval(context)

    # --- internals --------------------------------------------------------------------------
    def _output_calc(self, name: str) -> Callable[[Context, BasicVector], None]:
        if name == "hold":
            return lambda c, out: out.SetAtIndex(0, self.eval_result(c).hold)
        return lambda c, out: out.SetFromVector(self.eval_result(c).outputs[name])

    def _update(self, context: Context, discrete_state: DiscreteValues) -> None:
        discrete_state.get_mutable_vector(self._state).SetFromVector(
            self.eval_result(context).x_next)
