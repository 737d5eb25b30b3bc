"""A reproduced quantity, set beside the number the thesis prints (or ``None`` if it prints
none)."""

from __future__ import annotations

from typing import Any, Dict, Optional


def record(
    quantity: str,
    section: str,
    thesis: Optional[Any],
    reproduced: Any,
    tolerance: Optional[float],
    ok: bool,
    note: str = "",
) -> Dict[str, Any]:
    """One result record, as the reports and ``--json`` print it.

    Parameters
    ----------
    quantity : str
        What was reproduced.
    section : str
        The thesis section (and equation, table or figure) it comes from.
    thesis : object or None
        The value the thesis prints, or ``None`` if it prints none.
    reproduced : object
        The value reproduced here (JSON-serialisable).
    tolerance : float or None
        The tolerance ``ok`` was judged with, if any.
    ok : bool
        Whether the thesis' result is reproduced.
    note : str
        A remark for the report.

    Returns
    -------
    dict
        Keys ``quantity``, ``section``, ``thesis``, ``reproduced``, ``tolerance``, ``ok`` and
        ``note``.
    """
    return {
        "quantity": quantity,
        "section": section,
        "thesis": thesis,
        "reproduced": reproduced,
        "tolerance": tolerance,
        "ok": bool(ok),
        "note": note,
    }
