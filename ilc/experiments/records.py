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

A record is a frozen :class:`Record`, made by :func:`record`; :meth:`Record.to_json` gives the
dictionary that ``results.json`` and ``ilc experiment --json`` print, and
:meth:`Record.from_json` reads one back (also one written before statuses and checks existed).
"""

from __future__ import annotations

import math
import numbers
import re
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, replace
from typing import Any

STATUSES = ("match", "differs", "observed")

_NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")


def _is_bool(value: Any) -> bool:
    return isinstance(value, bool) or type(value).__name__ == "bool_"  # numpy.bool_ too


def _numbers(value: Any) -> tuple[list[float], str | None] | None:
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
        out: list[float] = []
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


def derive_status(thesis: Any, reproduced: Any, tolerance: float | None = None) -> str:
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
            close = all(x == y for x, y in zip(xs, ys, strict=True))
        else:
            close = all(abs(x - y) <= tolerance for x, y in zip(xs, ys, strict=True))
        return "match" if close else "differs"
    return "match" if _same_text(thesis, reproduced) else "differs"


@dataclass(frozen=True)
class Check:
    """A condition an experiment computed: did it hold, and what was it.

    Attributes
    ----------
    passed : bool
        Whether the condition held.
    what : str
        What was checked, e.g. ``"the fixed point's residual < 1e-10"``.
    """

    passed: bool
    what: str

    def to_json(self) -> dict[str, Any]:
        """``{"passed": bool, "what": str}``."""
        return {"passed": self.passed, "what": self.what}


@dataclass(frozen=True)
class Record:
    """One reproduced quantity, as the reports and ``--json`` print it (see :func:`record`).

    Attributes
    ----------
    quantity : str
        What was reproduced.
    section : str
        The thesis section (and equation, table or figure) it comes from.
    thesis : object or None
        The value the thesis prints, or ``None`` if it prints none.
    reproduced : object
        The value reproduced here (JSON-serialisable, numpy values included).
    tolerance : float or None
        The absolute tolerance against ``thesis`` (``None``: must be equal).
    status : str or None
        ``"match"``, ``"differs"`` or ``"observed"`` (:func:`derive_status`); ``None`` only in
        a record read from before statuses existed (:func:`status_of` derives it then).
    check : Check or None
        The computed condition behind the claim, ``None`` where nothing is checked.
    ok : bool
        No failed check (``check is None or check.passed`` for every record :func:`record`
        makes).
    note : str
        A remark for the report: for ``differs``, why; for ``observed``, the claim.
    experiment : str or None
        The experiment that produced it (set by the report's runner; ``None`` before).
    """

    quantity: str
    section: str
    thesis: Any
    reproduced: Any
    tolerance: float | None = None
    status: str | None = None
    check: Check | None = None
    ok: bool = True
    note: str = ""
    experiment: str | None = None

    def to_json(self) -> dict[str, Any]:
        """The record as a JSON object, in the key order :func:`record` has always used.

        ``experiment`` is present only once it is set.
        """
        out = {
            "quantity": self.quantity,
            "section": self.section,
            "thesis": self.thesis,
            "reproduced": self.reproduced,
            "tolerance": self.tolerance,
            "status": self.status,
            "check": None if self.check is None else self.check.to_json(),
            "ok": self.ok,
            "note": self.note,
        }
        if self.experiment is not None:
            out["experiment"] = self.experiment
        return out

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> Record:
        """A record from its JSON object (:meth:`to_json`), or from an older one.

        Missing keys take their defaults: no ``status`` (derived on demand by
        :func:`status_of`), no ``check``, ``ok`` from the check, an empty ``note``.
        """
        raw = data.get("check")
        check = (
            Check(bool(raw["passed"]), str(raw.get("what") or ""))
            if isinstance(raw, Mapping) and "passed" in raw
            else None
        )
        return cls(
            quantity=data["quantity"],
            section=data.get("section", ""),
            thesis=data.get("thesis"),
            reproduced=data.get("reproduced"),
            tolerance=data.get("tolerance"),
            status=data.get("status"),
            check=check,
            ok=bool(data.get("ok", check is None or check.passed)),
            note=data.get("note", ""),
            experiment=data.get("experiment"),
        )

    def in_experiment(self, name: str) -> Record:
        """This record, marked as produced by the experiment ``name``."""
        return replace(self, experiment=name)

    @property
    def failed(self) -> bool:
        """A failed check, or (a record without a check) a result that is not ``ok``."""
        return not self.check.passed if self.check is not None else not self.ok


def as_record(value: Record | Mapping[str, Any]) -> Record:
    """``value`` as a :class:`Record`: a record as it is, a JSON object through
    :meth:`Record.from_json`."""
    return value if isinstance(value, Record) else Record.from_json(value)


def as_records(values: Iterable[Record | Mapping[str, Any]]) -> list[Record]:
    """Every value of ``values`` as a :class:`Record` (see :func:`as_record`)."""
    return [as_record(v) for v in values]


def record(
    quantity: str,
    section: str,
    thesis: Any | None,
    reproduced: Any,
    tolerance: float | None = None,
    *,
    check: bool | None = None,
    what: str = "",
    note: str = "",
) -> Record:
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
    Record
        With ``status`` from :func:`derive_status`, ``check`` a :class:`Check` (or ``None``)
        and ``ok`` meaning ``check is None or check.passed``; :meth:`Record.to_json` gives
        the keys ``quantity``, ``section``, ``thesis``, ``reproduced``, ``tolerance``,
        ``status``, ``check`` (``{"passed": bool, "what": str}`` or ``None``), ``ok`` and
        ``note``.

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
    checked = None if check is None else Check(bool(check), what)
    return Record(
        quantity=quantity,
        section=section,
        thesis=thesis,
        reproduced=reproduced,
        tolerance=tolerance,
        status=derive_status(thesis, reproduced, tolerance),
        check=checked,
        ok=checked is None or checked.passed,
        note=note,
    )


def status_of(rec: Record) -> str:
    """The status of a record, derived again if it has none (a record from before statuses)."""
    if rec.status in STATUSES:
        return rec.status
    return derive_status(rec.thesis, rec.reproduced, rec.tolerance)
