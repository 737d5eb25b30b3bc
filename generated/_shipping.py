"""A model file's workspace sent to a machine without the file: packed here, installed there.

A Dask worker runs ``generated.get(spec)`` for a user's model, but its disk may hold neither
the model file nor the client's cache, and it need not have SymPy. :func:`pack` reads the
client's built workspace (``manifest.json``, ``<name>.c``, ``<name>.casadi``, ``<name>.pyi``;
never the declaration, which only a build runs) into a plain dict of bytes, and
:func:`install` publishes those files into the worker's own cache under the same key
(atomically, under the workspace's lock) and lets ``spec`` name it there; the worker compiles
the C with its own compiler (or falls back to CasADi) on first use, like any model.
"""

from __future__ import annotations

import re
from pathlib import Path

from . import _workspace
from .errors import InputError

#: The files of a workspace that travel (the declaration stays with its owner).
DECLARATION = "declaration.py"
_KEY = re.compile(r"[0-9a-f]{64}")
_FILE = re.compile(r"[A-Za-z0-9_.\-]+")


def pack(spec: str) -> dict | None:
    """The workspace of the model file ``spec`` (built first if missing), as shipped.

    Returns
    -------
    dict or None
        ``{"spec": str, "key": str, "files": {name: bytes}}``, or ``None`` if ``spec`` is not
        a model file (a shipped model, which every installation has).
    """
    from . import MODEL_NAMES

    if not isinstance(spec, str) or spec in MODEL_NAMES or not _workspace.is_spec(spec):
        return None
    _workspace.load(spec)
    key = _workspace._aliases.get(spec) or _workspace.workspace_key(*_workspace.resolve(spec))
    folder = _workspace.workspace_dir(key)
    files = {
        p.name: p.read_bytes()
        for p in sorted(folder.iterdir())
        if p.is_file() and p.name != DECLARATION
    }
    return {"spec": spec, "key": key, "files": files}


def _check(shipment: dict) -> tuple[str, str, dict]:
    try:
        spec, key, files = shipment["spec"], shipment["key"], dict(shipment["files"])
    except (KeyError, TypeError, ValueError):
        raise InputError("a model shipment must hold its spec, key and files") from None
    bad = [n for n in files if not (isinstance(n, str) and _FILE.fullmatch(n)) or n[0] == "."]
    if not isinstance(spec, str) or not isinstance(key, str) or not _KEY.fullmatch(key) or bad:
        raise InputError(f"a damaged model shipment (spec {spec!r}, files {bad or list(files)})")
    return spec, key, files


def install(shipment: dict) -> Path:
    """Publish a :func:`pack` result into this machine's cache; ``spec`` names it from now on.

    Returns
    -------
    Path
        The installed workspace's folder (the same key as on the packing machine).

    Raises
    ------
    InputError
        A damaged shipment, or one whose files hold no usable manifest.
    """
    spec, key, files = _check(shipment)
    folder = _workspace.workspace_dir(key)

    def write(tmp: Path) -> None:
        for name, data in files.items():
            (tmp / name).write_bytes(data)

    if _workspace.publish(folder, write) is None:
        raise InputError(f"model {spec!r}: the shipped workspace has no usable manifest")
    _workspace.alias(spec, key)
    return folder
