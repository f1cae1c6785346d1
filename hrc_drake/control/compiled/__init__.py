"""Compiled (numba) versions of the control math: the task-priority solver and one controller
tick per cell, for the per-iteration times the papers quote for compiled C (000 §4.1: "around
0.015 milliseconds"; 001 §6: "around 15 microseconds"; 003 §6: "around 12 microseconds").

Pure math like the rest of hrc_drake/control (no pydrake): every kernel takes flat float64
arrays and scalars. The numpy implementations (hrc_drake/control/*.py and the cells'
``control_math_tick`` functions) stay the reference; tests/control/test_compiled_*.py check that
the compiled results agree with them to 1e-12.

Modules (one concept per file):
  small_svd        one-sided Jacobi (Hestenes) SVD of the tiny matrices of a priority stack
  laws             scalar kernels of the constraint functions / switching the ticks share, and
                   their common rows (force, tracking, home), integration and status codes
  task_priority    the recursion of 000 Eqs 4-6 / 001 Eqs 5-7 on a packed stack, the ticks' solve
                   (solve_levels_into), and a wrapper with the signature of
                   hrc_drake.control.task_priority.solve_task_priority
  sanding_tick     000 Table 1 (KR6, 3 levels)
  guided_tick      001 §6 Table (Sawyer, 4 levels)
  wr_tick          003 Table 1 (workpiece robot, iiwa, 4 levels)
  str_tick         003 Table 2 (surface-treatment robot, KR6, 3 levels)

Kernels are ``@njit(cache=True, fastmath=False)``: compiled once per machine (numba's on-disk
cache next to the sources, or NUMBA_CACHE_DIR), and without fast-math so that the results stay
within rounding of the numpy reference.
"""

import hashlib as _hashlib
from pathlib import Path as _Path


def _drop_stale_cache() -> None:
    """numba invalidates a cached kernel only when *its own* file changes, not when a kernel it
    calls from another file does (the ticks call task_priority, which calls small_svd). So the
    package keeps a hash of all its sources next to numba's default cache (__pycache__) and
    deletes its own cache files (*.nbi, *.nbc) when the hash changed. (With NUMBA_CACHE_DIR set,
    clear that directory after editing these files.)"""
    here = _Path(__file__).resolve().parent
    digest = _hashlib.sha256()
    for path in sorted(here.glob("*.py")):
        digest.update(path.name.encode())
        digest.update(path.read_bytes())
    stamp = here / "__pycache__" / "compiled_sources.sha256"
    new = digest.hexdigest()
    try:
        if stamp.exists() and stamp.read_text() == new:
            return
        stamp.parent.mkdir(exist_ok=True)
        for cached in list(stamp.parent.glob("*.nbi")) + list(stamp.parent.glob("*.nbc")):
            cached.unlink(missing_ok=True)
        stamp.write_text(new)
    except OSError:           # read-only install: numba then falls back to its user cache dir
        pass


_drop_stale_cache()
