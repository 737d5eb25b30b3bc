"""``ilc models``: the generated models, their states, inputs, cycle and parameters."""

from __future__ import annotations

import argparse
from dataclasses import dataclass, field

from ilc.cli.argtypes import add_subcommand
from ilc.core.jsonio import dumps

NAME = "models"
SUMMARY = "list the generated models and their parameters"
ORDER = 10
EXAMPLES = ["ilc models", "ilc models --json"]


def add_arguments(sub) -> argparse.ArgumentParser:
    """Add ``ilc models`` to the subparsers ``sub``."""
    p = add_subcommand(sub, NAME, SUMMARY, examples=EXAMPLES)
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=run)
    return p


@dataclass
class ModelsJobResult:
    """The generated models with their state, inputs, functions and parameters."""

    models: list[dict] = field(default_factory=list)

    def to_json(self) -> dict:
        """The ``ilc models --json`` object."""
        return {"models": self.models}


def models_job() -> ModelsJobResult:
    """Describe every generated model (from the manifest; nothing is compiled)."""
    import generated

    out = ModelsJobResult()
    for name in generated.MODEL_NAMES:
        out.models.append(describe(name, generated.get(name)))
    return out


def describe(name: str, model) -> dict:
    """One model's entry of ``ilc models --json`` (also ``ilc model show``'s)."""
    return {
        "name": name,
        "description": model.description,
        "state": list(model.state_names),
        "inputs": list(model.input_names),
        "walker": model.is_walker,
        "functions": list(model.function_names)
        + ["rollout", "rollout_sens"]
        + (["walk_segment"] if model.is_walker and not model.multi_phase else [])
        + (["walk_phase"] if model.multi_phase else []),
        "phases": [
            {
                "name": ph["name"],
                "locks": ph["locks"],
                "events": [
                    {"name": e["name"], "next_phase": e["next_phase"]} for e in ph["events"]
                ],
            }
            for ph in model.cycle
        ],
        "parameters": [
            {
                "name": p.name,
                "default": p.default,
                "unit": p.unit,
                "range": p.range_text(),
                "description": p.description,
            }
            for p in model.parameters
        ],
    }


def run(args: argparse.Namespace) -> int:
    """``ilc models``: every generated model (:func:`models_job`), as text or JSON."""
    result = models_job()
    if args.json:
        print(dumps(result.to_json(), indent=2))
        return 0
    for m in result.models:
        print_model(m)
    return 0


def print_model(m: dict) -> None:
    """One model of :func:`models_job`, then a blank line."""
    print(f"{m['name']}: {m['description']}")
    print(f"  state  {', '.join(m['state'])}")
    print(f"  inputs {', '.join(m['inputs'])}")
    if len(m["phases"]) > 1:
        cycle = " -> ".join(
            f"{ph['name']}" + "".join(f" -> [{e['name']}]" for e in ph["events"])
            for ph in m["phases"]
        )
        locks = "; ".join(f"{ph['name']} {', '.join(ph['locks']) or 'none'}" for ph in m["phases"])
        print(f"  cycle  {cycle} (locks: {locks})")
    print(f"  {'parameter':<10} {'default':>9}  {'unit':<10} {'range':<26} description")
    for p in m["parameters"]:
        print(
            f"  {p['name']:<10} {p['default']:>9g}  {p['unit']:<10} {p['range']:<26} "
            f"{p['description']}"
        )
    print(f"  functions: {', '.join(m['functions'])}")
    print()
