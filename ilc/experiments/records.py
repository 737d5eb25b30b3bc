"""A reproduced quantity, set beside the number the thesis prints (or ``None`` if it prints none)."""

from __future__ import annotations

from typing import Any, Dict, Optional


def record(quantity: str, section: str, thesis: Optional[Any], reproduced: Any, tolerance: Optional[float],
           ok: bool, note: str = "") -> Dict[str, Any]:
    return {"quantity": quantity, "section": section, "thesis": thesis, "reproduced": reproduced,
            "tolerance": tolerance, "ok": bool(ok), "note": note}
