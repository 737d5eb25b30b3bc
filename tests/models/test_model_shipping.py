"""A model file's workspace packed in one cache and installed in another, where the file and
its declaration are absent: the spec loads there and computes the same numbers."""

from __future__ import annotations

import numpy as np
import pytest
from user_model_support import PENDULUMS, cache_env

import ilc.models  # noqa: F401  (registers the builder)
from generated import _shipping, _workspace
from ilc.errors import InputError


def test_packed_workspace_installs_and_loads_without_its_file(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "pendulums.py").write_text(PENDULUMS)
    spec = "pendulums.py:SHORT"
    with cache_env(tmp_path / "client"):
        shipment = _shipping.pack(spec)
        here = _workspace.load(spec).dynamics([0.3, 0.0], [0.0])
    assert _shipping.DECLARATION not in shipment["files"]
    assert {"manifest.json", "short_pendulum.c"} <= set(shipment["files"])
    (tmp_path / "pendulums.py").unlink()  # the other machine never had it
    monkeypatch.setattr(_workspace, "_loaded", {})
    monkeypatch.setattr(_workspace, "_aliases", {})
    with cache_env(tmp_path / "worker"):
        folder = _shipping.install(shipment)
        assert folder.parent.parent == tmp_path / "worker"
        assert not (folder / _shipping.DECLARATION).exists()
        assert _workspace.is_spec(spec)
        there = _workspace.load(spec, build=False)
        assert there.spec == spec
        np.testing.assert_allclose(there.dynamics([0.3, 0.0], [0.0]), here)
        assert _shipping.install(shipment) == folder  # a second install finds it published


def test_shipped_models_are_not_packed_and_damaged_shipments_are_refused():
    assert _shipping.pack("compass_gait") is None
    assert _shipping.pack(None) is None
    with pytest.raises(InputError, match="spec, key and files"):
        _shipping.install({"spec": "x.py"})
    bad = {"spec": "x.py", "key": "0" * 64, "files": {"../evil": b""}}
    with pytest.raises(InputError, match="damaged model shipment"):
        _shipping.install(bad)
