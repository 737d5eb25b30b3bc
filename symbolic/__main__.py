"""``python -m symbolic regenerate [--out DIR] [--model NAME ...]``.

This is what ``make regenerate`` runs.
"""

import argparse
import sys
import time
from pathlib import Path

from .codegen import regenerate
from .models import MODEL_MODULES


def main(argv=None) -> int:
    """Parse ``argv`` and regenerate; returns the exit status."""
    parser = argparse.ArgumentParser(prog="python -m symbolic")
    sub = parser.add_subparsers(dest="command", required=True)
    regen = sub.add_parser(
        "regenerate", help="derive the models and write C sources and the manifest"
    )
    regen.add_argument(
        "--out", type=Path, default=Path(__file__).resolve().parent.parent / "generated"
    )
    regen.add_argument(
        "--model",
        action="append",
        choices=MODEL_MODULES,
        help="only this model (repeatable; default: all)",
    )
    args = parser.parse_args(argv)
    t0 = time.perf_counter()
    print(f"regenerating into {args.out}")
    regenerate(args.out, args.model or MODEL_MODULES, log=lambda line: print(line, flush=True))
    print(f"done in {time.perf_counter() - t0:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
