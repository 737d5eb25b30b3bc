"""The fuzz cases that fail on today's code, each with the issue-23 item that fixes it.

``{case id: issue item}``. The fuzz tests turn a listed case into a strict xfail: once the
runtime is fixed, the case passes, the xfail fails, and its line must be removed here.
"""

KNOWN: dict[str, str] = {}
