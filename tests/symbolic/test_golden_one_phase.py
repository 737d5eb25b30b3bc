"""Golden test: the one-phase walkers' generated functions did not change with multi-phase
support.

``golden/one_phase_walkers.json`` was written from the generated files of commit ``acf9eac``,
the last before walkers became cycles of phases (compass gait and compass gait with torso
are now one-phase instances of the same declaration). Every function it lists must still
exist with the same shapes and the same CasADi serialisation (the same expression graph,
hence the same numbers); new functions may be added.
"""

import hashlib
import json
from pathlib import Path

import pytest

import generated

GOLDEN = json.loads((Path(__file__).parent / "golden" / "one_phase_walkers.json").read_text())
GENERATED = Path(generated.__file__).parent


def _serialised(name):
    lines = (GENERATED / f"{name}.casadi").read_text().splitlines()
    return dict(line.split("\t", 1) for line in lines)


@pytest.mark.parametrize("name", sorted(GOLDEN["models"]))
def test_one_phase_walker_functions_are_unchanged(name):
    golden = GOLDEN["models"][name]["functions"]
    entry = generated.manifest()["models"][name]
    current = _serialised(name)
    for fname, want in golden.items():
        assert fname in current, f"{name}.{fname} disappeared"
        got = hashlib.sha256(current[fname].encode()).hexdigest()
        assert got == want["serialized_sha256"], f"{name}.{fname} changed"
        assert entry["functions"][fname] == want["spec"]
    assert len(entry["cycle"]) == 1 and entry["cycle"][0]["events"][0]["name"] == "heel_strike"
