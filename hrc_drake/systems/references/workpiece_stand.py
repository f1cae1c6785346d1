"""WorkpieceStandTrajectory: scripted relocation of the door panel during a run.

000 §5.3 relocates the car door by hand during the second (≈1m09s) and third (≈3m00s)
experiments; the paper gives no trajectory. Here the stand of models/workpieces/
workpiece_stand.sdf (joints x, y, z, yaw, PD-driven by the plant's implicit PD actuators) follows
a scripted sequence of moves, each a minimum-jerk (quintic) blend from the stand pose at the
start of the move to its target over its duration (zero velocity and acceleration at both ends:
a person pushing a stand on wheels starts and stops smoothly). The guided cell's plate support
(001 §7.3: the plate lifted and held above the table) uses the same script on its six joints.

Output "desired_state" (2n) = [q, q̇] for the support model instance's desired-state input port
(n = 4 for the stand: [x y z yaw, ẋ ẏ ż yaw_rate]); "stand_q" (n) the same positions. Pure
function of time: no state.
"""


from dataclasses import dataclass, field

import numpy as np
from pydrake.systems.framework import BasicVector, Context, LeafSystem


@dataclass
class RelocationMove:
    """One relocation: from t_start, over duration seconds, to target [x y z yaw] (m, rad) of the
    stand joints (relative to the stand's home pose)."""

    t_start: float = 0.0
    duration: float = 3.0
    target: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0, 0.0])


@dataclass
class RelocationScript:
    """The stand's scripted motion: initial joint values and a list of moves (in time order)."""

    initial: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0, 0.0])
    moves: list[RelocationMove] = field(default_factory=list)

    def validate(self, prefix: str = "relocation") -> None:
        from hrc_drake.config import ConfigError

        n = len(self.initial)
        if n < 1 or not np.all(np.isfinite(self.initial)):
            raise ConfigError(f"{prefix}.initial: must be finite joint values, e.g. [x y z yaw] (got {self.initial})")
        t_prev = -np.inf
        for i, m in enumerate(self.moves):
            key = f"{prefix}.moves[{i}]"
            if len(m.target) != n or not np.all(np.isfinite(m.target)):
                raise ConfigError(f"{key}.target: must be {n} finite values like initial (got {m.target})")
            if not (np.isfinite(m.duration) and m.duration > 0):
                raise ConfigError(f"{key}.duration: must be > 0 (got {m.duration})")
            if not (np.isfinite(m.t_start) and m.t_start >= t_prev):
                raise ConfigError(f"{key}.t_start: moves must not overlap and be in time order (got {m.t_start})")
            t_prev = m.t_start + m.duration

    def evaluate(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """Joint positions (n,) and velocities (n,) at time t (n = len(initial))."""
        q = np.asarray(self.initial, float).copy()
        v = np.zeros(q.size)
        for m in self.moves:
            target = np.asarray(m.target, float)
            if t >= m.t_start + m.duration:
                q = target.copy()
                v = np.zeros(q.size)
                continue
            if t > m.t_start:
                s = (t - m.t_start) / m.duration
                h = 10 * s**3 - 15 * s**4 + 6 * s**5
                hd = (30 * s**2 - 60 * s**3 + 30 * s**4) / m.duration
                v = (target - q) * hd
                q = q + (target - q) * h
            break
        return q, v

    def end_time(self) -> float:
        return max([m.t_start + m.duration for m in self.moves], default=0.0)


class WorkpieceStandTrajectory(LeafSystem):
    """Desired state of a workpiece support's n PD-driven joints from a RelocationScript (see
    module; n = len(script.initial): 4 for the sanding cell's stand, 6 for the guided cell's plate
    support, hrc_drake/cells/guided/scene.py)."""

    def __init__(self, script: RelocationScript) -> None:
        super().__init__()
        script.validate()
        self._script = script
        n = len(script.initial)
        self.DeclareVectorOutputPort("desired_state", 2 * n, self._calc_desired)
        self.DeclareVectorOutputPort("stand_q", n, self._calc_q)

    @property
    def script(self) -> RelocationScript:
        return self._script

    def toggle(self, t: float, away, duration: float) -> list[float] | None:
        """An interactive run's relocation (hrc_drake/cells/common/live_session.py): from time t,
        a move over `duration` s to `away` if the support is at its initial pose, else back to
        it. Returns the target, or None (nothing changed) while an earlier move is under way.
        The output is a function of time only, so the next evaluation follows the new move."""
        if t < self._script.end_time():
            return None
        home = [float(v) for v in self._script.initial]
        at_home = np.allclose(self._script.evaluate(t)[0], home, atol=1e-9)
        target = [float(v) for v in away] if at_home else home
        moves = self._script.moves + [RelocationMove(t_start=float(t), duration=float(duration), target=target)]
        script = RelocationScript(initial=home, moves=moves)
        script.validate()
        self._script = script
        return target

    def _calc_desired(self, context: Context, out: BasicVector) -> None:
        q, v = self._script.evaluate(context.get_time())
        out.SetFromVector(np.concatenate([q, v]))

    def _calc_q(self, context: Context, out: BasicVector) -> None:
        out.SetFromVector(self._script.evaluate(context.get_time())[0])
