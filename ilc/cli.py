"""The ``ilc`` command line (also ``python -m ilc``).

Subcommands print a human-readable table by default and one JSON object with ``--json``.
Errors in the input are reported in one line on stderr with exit status 2.
"""

from __future__ import annotations

import argparse
import json
import sys
from typing import List, Optional


class UsageError(ValueError):
    """Bad input from the command line: reported without a traceback."""


def _cmd_models(args) -> int:
    import generated

    out = []
    for name in generated.MODEL_NAMES:
        model = generated.get(name)
        out.append({
            "name": name,
            "description": model.description,
            "state": list(model.state_names),
            "inputs": list(model.input_names),
            "walker": model.is_walker,
            "functions": list(model.function_names),
            "parameters": [{"name": p.name, "default": p.default, "unit": p.unit, "range": p.range_text(),
                            "description": p.description} for p in model.parameters],
        })
    if args.json:
        print(json.dumps({"models": out}, indent=2))
        return 0
    for m in out:
        print(f"{m['name']}: {m['description']}")
        print(f"  state  {', '.join(m['state'])}")
        print(f"  inputs {', '.join(m['inputs'])}")
        print(f"  {'parameter':<10} {'default':>9}  {'unit':<10} {'range':<26} description")
        for p in m["parameters"]:
            print(f"  {p['name']:<10} {p['default']:>9g}  {p['unit']:<10} {p['range']:<26} {p['description']}")
        print(f"  functions: {', '.join(m['functions'])}")
        print()
    return 0


def _cmd_bench(args) -> int:
    from . import bench

    results = bench.run(quick=args.quick, only=args.only, log=(lambda s: None) if args.json else print)
    if args.json:
        print(json.dumps({"benchmarks": results}, indent=2))
    else:
        print(bench.format_table(results))
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="ilc", description="Iterative learning control for walking robots.")
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("models", help="list the generated models and their parameters")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=_cmd_models)

    p = sub.add_parser("bench", help="time compiled code against the baselines a user would write")
    p.add_argument("--json", action="store_true", help="print JSON: {\"benchmarks\": [...]}")
    p.add_argument("--quick", action="store_true", help="fewer repetitions (for smoke tests)")
    p.add_argument("--only", action="append", metavar="NAME", help="run only this benchmark (repeatable)")
    p.set_defaults(func=_cmd_bench)
    return parser


def main(argv: Optional[List[str]] = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except (UsageError, ValueError) as exc:
        print(f"ilc {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"ilc {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
