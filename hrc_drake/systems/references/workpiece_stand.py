"""WorkpieceStandTrajectory: scripted relocation of the door panel during a run.

000 §5.3 relocates the car door by hand during the second (≈1m09s) and third (≈3m00s)
experiments; the paper gives no trajectory. Here the stand of models/workpieces/
workpiece_stand.sdf (joints x, y, z, yaw, PD-driven by the plant's implicit PD actuators) follows
a scripted sequence of moves, each a minimum-jerk (quintic) blend from the stand pose at the
start of the move to its target over its duration (zero velocity and acceleration at both ends:
a person pushing a stand on wheels starts and stops smoothly).

Output "desired_state" (8) = [x y z yaw, ẋ ẏ ż yaw_rate] for the stand model instance's
desired-state input port; "stand_q" (4) the same positions. Pure function of time: no state.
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

        if len(self.initial) != 4 or not np.all(np.isfinite(self.initial)):
            raise ConfigError(f"{prefix}.initial: must be 4 finite values [x y z yaw] (got {self.initial})")
        t_prev = -np.inf
        for i, m in enumerate(self.moves):
            key = f"{prefix}.moves[{i}]"
            if len(m.target) != 4 or not np.all(np.isfinite(m.target)):
                raise ConfigError(f"{key}.target: must be 4 finite values [x y z yaw] (got {m.target})")
            if not (np.isfinite(m.duration) and m.duration > 0):
                raise ConfigError(f"{key}.duration: must be > 0 (got {m.duration})")
            if not (np.isfinite(m.t_start) and m.t_start >= t_prev):
                raise ConfigError(f"{key}.t_start: moves must not overlap and be in time order (got {m.t_start})")
            t_prev = m.t_start + m.duration

    def evaluate(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """Stand joint positions (4,) and velocities (4,) at time t."""
        q = np.asarray(self.initial, float).copy()
        v = np.zeros(4)
        for m in self.moves:
            target = np.asarray(m.target, float)
            if t >= m.t_start + m.duration:
                q = target.copy()
                v = np.zeros(4)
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
    """Desired state of the stand's four PD-driven joints from a RelocationScript (see module)."""

    def __init__(self, script: RelocationScript) -> None:
        super().__init__()
        script.validate()
        self._script = script
        self.DeclareVectorOutputPort("desired_state", 8, self._calc_desired)
        self.DeclareVectorOutputPort("stand_q", 4, self._calc_q)

    def _calc_desired(self, context: Context, out: BasicVector) -> None:
        q, v = self._script.evaluate(context.get_time())
        out.SetFromVector(np.concatenate([q, v]))

    def _calc_q(self, context: Context, out: BasicVector) -> None:
        out.SetFromVector(self._script.evaluate(context.get_time())[0])
