"""Checkpoints of long runs: JSON written atomically, guarded by a checksum and the run's settings.

A checkpoint holds everything a run needs to continue (floats are written with ``repr``, which
round-trips exactly), so a run killed part-way and resumed ends bit for bit where an
uninterrupted run would. Loading refuses a file whose checksum does not match (corrupt or
truncated) or whose settings differ from the run being resumed.
"""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
from pathlib import Path
from typing import Any, Dict, Optional

FORMAT = 1


class CheckpointError(ValueError):
    """A checkpoint that cannot be used: corrupt, truncated, or from a different run."""


def _digest(payload: str) -> str:
    return hashlib.sha256(payload.encode()).hexdigest()


def save(path, state: Dict[str, Any], settings: Dict[str, Any]) -> None:
    """Write ``state`` for the run described by ``settings``, atomically (temp file + rename)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    payload = json.dumps({"format": FORMAT, "settings": settings, "state": state}, sort_keys=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
    with os.fdopen(fd, "w") as fh:
        fh.write(json.dumps({"sha256": _digest(payload), "payload": payload}))
    os.replace(tmp, path)


def load(path, settings: Dict[str, Any]) -> Optional[Dict[str, Any]]:
    """The saved state, or ``None`` if there is no file; ``CheckpointError`` if it is unusable."""
    path = Path(path)
    if not path.exists():
        return None
    try:
        outer = json.loads(path.read_text())
        payload = outer["payload"]
        if _digest(payload) != outer["sha256"]:
            raise CheckpointError(f"checkpoint {path} is corrupt (checksum mismatch); delete it to start afresh")
        inner = json.loads(payload)
    except (OSError, ValueError, KeyError, TypeError) as exc:
        if isinstance(exc, CheckpointError):
            raise
        raise CheckpointError(f"checkpoint {path} is unreadable ({type(exc).__name__}); delete it to start afresh"
                              ) from None
    if inner.get("format") != FORMAT:
        raise CheckpointError(f"checkpoint {path} has format {inner.get('format')}, expected {FORMAT}")
    if inner["settings"] != json.loads(json.dumps(settings, sort_keys=True)):
        raise CheckpointError(f"checkpoint {path} belongs to a run with other settings; use another file")
    return inner["state"]
