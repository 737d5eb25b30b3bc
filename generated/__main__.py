"""``python -m generated build|clean``: compile every model into the cache, or empty it."""

import argparse
import sys
import time

from . import MODEL_NAMES, _build, get


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m generated")
    parser.add_argument("command", choices=("build", "clean"))
    args = parser.parse_args(argv)
    if args.command == "clean":
        print(f"removed {_build.clean()} file(s) from {_build.cache_dir()}")
        return 0
    for name in MODEL_NAMES:
        t0 = time.perf_counter()
        backend = get(name).load()
        print(f"  {name}: {backend} back end ready in {time.perf_counter() - t0:.2f} s")
    print(f"cache: {_build.cache_dir()}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
