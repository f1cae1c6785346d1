"""The named experiments, `hrc-drake list` order."""

from __future__ import annotations

from hrc_drake.experiments.base import Experiment


def _load() -> dict[str, Experiment]:
    from hrc_drake.cells.dc_motor.experiments import DcMotorSmc

    experiments: list[Experiment] = [DcMotorSmc()]
    try:
        from hrc_drake.cells.sanding.experiments import SandingApproach, SandingBoundary, SandingManualAuto
    except ImportError:  # the sanding cell is optional while it is being assembled
        pass
    else:
        experiments += [SandingApproach(), SandingBoundary(), SandingManualAuto()]
    return {e.name: e for e in experiments}


EXPERIMENTS: dict[str, Experiment] = _load()
