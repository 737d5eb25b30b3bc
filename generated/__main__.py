"""``python -m generated build|clean``: compile every model into the cache, or empty it.

``clean`` removes only this project's libraries (and their sidecars, locks and temporary
files) from the configured cache; other files in the same directory are left alone.
"""

import argparse
import sys
import time

from . import MODEL_NAMES, _build, get


def main(argv=None) -> int:
    """Parse ``argv`` and run the command; returns the exit status."""
    parser = argparse.ArgumentParser(prog="python -m generated")
    parser.add_argument("command", choices=("build", "clean"))
    args = parser.parse_args(argv)
    if args.command == "clean":
        errors: list = []
        removed = _build.clean(MODEL_NAMES, errors)
        print(f"removed {removed} file(s) from {_build.configured_cache_dir()}")
        for err in errors:
            print(f"could not remove {err}", file=sys.stderr)
        return 1 if errors else 0
    for name in MODEL_NAMES:
        t0 = time.perf_counter()
        backend = get(name).load()
        print(f"  {name}: {backend} back end ready in {time.perf_counter() - t0:.2f} s")
    print(f"cache: {_build.cache_dir()}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
