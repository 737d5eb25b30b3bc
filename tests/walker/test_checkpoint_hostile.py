"""Sizes read from a checkpoint pass the memory budget like flags: a history that claims more
rows than its file holds, or more than the budget, is refused in one line before anything is
allocated."""

import hashlib
import json
import tracemalloc

import pytest
from conftest import model

from ilc.errors import InputError
from ilc.walker import checkpoint as ckpt
from ilc.walker import history_file
from ilc.walker.pd_ilc import history_width
from ilc.walker.reference import make_reference
from ilc.walker.run import WalkLearnSpec, run_spec

cg = model("compass_gait")


@pytest.fixture(scope="module")
def saved(tmp_path_factory):
    """A genuine 30-step checkpoint: its path, inner payload, shapes and width."""
    path = tmp_path_factory.mktemp("ck") / "run.json"
    run_spec(cg, WalkLearnSpec.defaults_for(cg, steps=30, continuation_steps=10), checkpoint=path)
    inner = json.loads(json.loads(path.read_text())["payload"])
    m = make_reference(cg).samples
    return path, inner, {"x0": (cg.n_x,), "u": (m, cg.n_u)}, history_width(cg, m)


def _claiming(inner: dict, rows: int) -> str:
    """The checkpoint with ``state.k`` and its history edited to ``rows`` rows, consistent
    (bytes to match) and sealed with a valid digest, as a hand-edited file would be."""
    inner = json.loads(json.dumps(inner))
    hist = inner["state"]["history"]
    hist["bytes"] += (rows - hist["rows"]) * hist["width"] * 8
    hist["rows"] = inner["state"]["k"] = rows
    payload = json.dumps(inner)
    return json.dumps({"sha256": hashlib.sha256(payload.encode()).hexdigest(), "payload": payload})


@pytest.mark.parametrize(
    ("rows", "max_memory", "message"),
    [
        (10**15, None, "claims 1000000000000000 rows"),  # 213 PiB and more: over any budget
        (10**6, None, "does not match"),  # within budget, but the file does not hold them
        (10**6, 1024**2, "--max-memory"),  # over the run's --max-memory
    ],
)
def test_a_checkpoint_claiming_huge_rows_is_refused_before_allocating(
    saved, tmp_path, rows, max_memory, message
):
    from ilc.core.resources import limit_named

    path, inner, shapes, width = saved
    edited = tmp_path / "run.json"
    edited.write_text(_claiming(inner, rows))
    history_file.history_path(edited).write_bytes(history_file.history_path(path).read_bytes())
    tracemalloc.start()
    try:
        with limit_named("--max-memory"), pytest.raises(InputError) as err:
            ckpt.load(edited, inner["settings"], shapes, width, max_memory)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    text = str(err.value)
    assert message in text and str(edited) in text and "\n" not in text
    assert peak < 10 * 1024**2  # nothing of the claimed size was allocated


def test_the_unedited_checkpoint_still_loads(saved):
    path, inner, shapes, width = saved
    state = ckpt.load(path, inner["settings"], shapes, width, max_memory=1024**3)
    assert state["k"] == 30 and state["history"].shape == (30, width)


def test_a_huge_checkpoint_file_is_refused_by_its_size_before_it_is_read(saved, tmp_path):
    path, inner, shapes, width = saved
    big = tmp_path / "run.json"
    big.write_text(" " * (2 * 1024**2) + path.read_text())  # valid JSON, 2 MiB of blanks
    with pytest.raises(InputError, match=r"checkpoint .*run.json \(2.0 MiB\)"):
        ckpt.load(big, inner["settings"], shapes, width, max_memory=5 * 1024**2)
