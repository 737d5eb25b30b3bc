"""A reproduced quantity, set beside the number the thesis prints (or ``None`` if it prints
none), with the check that supports it.

Every record carries a ``status``, derived here from ``thesis``, ``reproduced`` and
``tolerance`` (never set by hand):

- ``"match"``: the thesis prints a number and ours is within the stated tolerance (equal, if
  no tolerance is stated);
- ``"differs"``: the thesis prints a number and ours is not; the record's ``note`` must say why
  (the thesis' reference, its typo, its own gains, ...);
- ``"observed"``: the thesis prints no number; ours is shown, with the qualitative claim it
  supports in the quantity or the note.

Separately, a record may carry a ``check``: ``{"passed": bool, "what": "..."}``, a condition
computed by the experiment that can fail (``None`` where nothing is checked). ``ok`` is kept
for compatibility and means "no failed check": a ``differs`` row is not a failure.
"""

from __future__ import annotations

import math
import numbers
import re
from typing import Any, Dict, List, Optional, Tuple

STATUSES = ("match", "differs", "observed")

_NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")


def _is_bool(value: Any) -> bool:
    return isinstance(value, bool) or type(value).__name__ == "bool_"  # numpy.bool_ too


def _numbers(value: Any) -> Optional[Tuple[List[float], Optional[str]]]:
    """The numbers in ``value`` and, for a string, its text with the numbers blanked out.

    ``None`` if ``value`` holds no number (or anything other than numbers, lists of numbers
    and strings).
    """
    if value is None or _is_bool(value):
        return None
    if isinstance(value, numbers.Real):
        return [float(value)], None
    if isinstance(value, str):
        found = _NUMBER.findall(value)
        if not found:
            return None
        text = " ".join(_NUMBER.sub("#", value).lower().split())
        return [float(x) for x in found], text
    if hasattr(value, "tolist") and not isinstance(value, (list, tuple)):  # numpy
        return _numbers(value.tolist())
    if isinstance(value, (list, tuple)):
        out: List[float] = []
        for item in value:
            inner = _numbers(item)
            if inner is None or inner[1] is not None:
                return None
            out += inner[0]
        return (out, None) if out else None
    return None


def _same_text(a: Any, b: Any) -> bool:
    if isinstance(a, str) and isinstance(b, str):
        return " ".join(a.lower().split()) == " ".join(b.lower().split())
    try:
        return bool(a == b)
    except Exception:  # an array comparison, or a type that refuses ==
        return False


def derive_status(thesis: Any, reproduced: Any, tolerance: Optional[float] = None) -> str:
    """``"match"``, ``"differs"`` or ``"observed"``, from the thesis' and our value.

    Numbers compare as ``|ours - thesis| <= tolerance`` (exactly equal if ``tolerance`` is
    ``None``); lists compare element by element and must have the same length; a string like
    ``"fell at step 696"`` compares by its numbers (and, against another string, by its words
    too); anything else (booleans, plain strings) compares by equality. A thesis value of
    ``None`` means the thesis prints no number: ``"observed"``.
    """
    if thesis is None:
        return "observed"
    a, b = _numbers(thesis), _numbers(reproduced)
    if a is not None and b is not None:
        (xs, text_a), (ys, text_b) = a, b
        if len(xs) != len(ys) or (text_a is not None and text_b is not None and text_a != text_b):
            return "differs"
        if tolerance is None:
            close = all(x == y for x, y in zip(xs, ys))
        else:
            close = all(abs(x - y) <= tolerance for x, y in zip(xs, ys))
        return "match" if close else "differs"
    return "match" if _same_text(thesis, reproduced) else "differs"


def record(
    quantity: str,
    section: str,
    thesis: Optional[Any],
    reproduced: Any,
    tolerance: Optional[float] = None,
    *,
    check: Optional[bool] = None,
    what: str = "",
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
        The absolute tolerance ours is compared to the thesis' value with (``None``: must be
        equal). Only meaningful with a ``thesis`` value.
    check : bool or None
        The outcome of a condition the experiment computed and that supports the claim
        (``None``: nothing is checked). Keyword only.
    what : str
        What ``check`` checked, e.g. ``"the fixed point's residual < 1e-10"``; required with
        a ``check``, refused without one.
    note : str
        A remark for the report: for ``differs``, why; for ``observed``, the claim.

    Returns
    -------
    dict
        Keys ``quantity``, ``section``, ``thesis``, ``reproduced``, ``tolerance``, ``status``
        (see :func:`derive_status`), ``check`` (``{"passed": bool, "what": str}`` or
        ``None``), ``ok`` (``check is None or check["passed"]``) and ``note``.

    Raises
    ------
    ValueError
        A ``check`` without ``what``, ``what`` without a ``check``, or a negative or
        non-finite ``tolerance``.
    """
    if tolerance is not None and not (math.isfinite(tolerance) and tolerance >= 0):
        raise ValueError(f"{quantity}: tolerance must be a finite number >= 0, not {tolerance!r}")
    if check is not None and not what.strip():
        raise ValueError(f"{quantity}: a check needs `what` to say what it checked")
    if check is None and what:
        raise ValueError(f"{quantity}: `what` ({what!r}) given without a check")
    checked = None if check is None else {"passed": bool(check), "what": what}
    return {
        "quantity": quantity,
        "section": section,
        "thesis": thesis,
        "reproduced": reproduced,
        "tolerance": tolerance,
        "status": derive_status(thesis, reproduced, tolerance),
        "check": checked,
        "ok": checked is None or checked["passed"],
        "note": note,
    }


def status_of(rec: Dict[str, Any]) -> str:
    """The status of a record, derived again if it has none (a record from before statuses)."""
    status = rec.get("status")
    if status in STATUSES:
        return status
    return derive_status(rec.get("thesis"), rec.get("reproduced"), rec.get("tolerance"))
