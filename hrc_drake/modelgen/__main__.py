"""``python -m hrc_drake.modelgen [--check] [--out DIR]``: regenerate models/ from the robot data.

With ``--check`` nothing is written; the exit status is 1 if any generated file is missing or
differs from a fresh generation (the stale paths are printed), else 0.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from hrc_drake.modelgen.generate import DEFAULT_MODELS_DIR, check_all, write_all


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m hrc_drake.modelgen", description=__doc__)
    parser.add_argument("--check", action="store_true", help="only compare; exit 1 if stale")
    parser.add_argument("--out", type=Path, default=DEFAULT_MODELS_DIR, help="models folder (default: repo models/)")
    args = parser.parse_args(argv)
    if args.check:
        stale = check_all(args.out)
        for rel in stale:
            print(f"stale: {args.out / rel}")
        if stale:
            print("run `python -m hrc_drake.modelgen` to regenerate", file=sys.stderr)
            return 1
        print(f"models up to date in {args.out}")
        return 0
    for path in write_all(args.out):
        print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
