"""The fuzz cases that fail on today's code, each with the issue-23 item that fixes it.

``{case id: issue item}``. A case id is the test's id: ``COMMAND FLAG CLASS`` for the CLI
fuzz (``test_cli_fuzz.py``), ``READER MUTATION`` for the file fuzz (``test_file_fuzz.py``).
The fuzz tests turn a listed case into a strict xfail: once the runtime is fixed the case
passes, the xfail fails ("XPASS(strict)"), and its line must be removed from this table.
"""

_FOREIGN = "data loss: --out overwrites a foreign file (optimise-gait --out thesis.tex)"
_PATHS = "data loss: paths are not really checked before computing (probe writability first)"
_BOUNDS = "memory guard: sizes and grids are bounded before they are built"
_NAMES = "messages name internal names (max_memory): name the flag, --max-memory"
_ODD = "tracebacks: odd flag values (OverflowError, UnicodeEncodeError, symlink-loop RuntimeError)"
_EXTREME = (
    "tracebacks: plausible and extreme parameters (NoGaitError, LinAlgError; name the parameter)"
)
_PLOT = "tracebacks: plot-sweep on unusual input"
_PLOT_OUT = "silent wrong answers: plot-sweep --out race/ writes race.png but prints 'wrote race'"
_NEW_FLOAT = "go further (new): a flag of type float accepts nan/inf (sweep gains --sample-time)"
_NEW_LOOP = (
    "go further (new): --out/--checkpoint onto the user's symlink replaces the link with a "
    "regular file (a foreign file overwritten)"
)

_JOURNAL = "tracebacks: corrupted sweep journals (KeyError 'status', OverflowError, KeyError)"
_POINT = "silent wrong answers: a journal line with point 99999 or -5 is accepted (601 of 600)"
_MANIFEST = (
    "go further: file fuzz of the manifest: generated/manifest.json is not validated on load "
    "(a damaged one gives a traceback, an unknown format is used)"
)
_CACHE = (
    "go further (new): sweep walk-gains caches its prepared reference by the gait file's "
    "path (ilc/sweep/walking.py _prepared), so a gait file changed between two runs in one "
    "process is not read again"
)

_GAIT_INT = (
    "go further (new): file fuzz of the gait file: a count edited to 1e400 ('iterations') "
    "escapes GaitResult.load as OverflowError (int(inf) is not caught)"
)

KNOWN: dict[str, str] = {
    # -- test_cli_fuzz.py -------------------------------------------------------------
    "optimise-gait --out user-file": _FOREIGN,
    "sweep gains --out symlink-loop": _NEW_LOOP,
    "sweep walk-gains --out symlink-loop": _NEW_LOOP,
    "sweep uncertainty --out symlink-loop": _NEW_LOOP,
    "walk-learn --checkpoint symlink-loop": _NEW_LOOP,
    "walk-learn --checkpoint unwritable": _PATHS,
    "walk-learn --plot-dir unwritable": _PATHS,
    "walk-learn --plot-dir symlink-loop": _PATHS,
    "walk-learn --animate unwritable": _PATHS,
    "walk-learn --animate symlink-loop": _PATHS,
    "sweep gains --samples huge-int": _BOUNDS,
    "sweep walk-gains --steps huge-int": _BOUNDS,
    "sweep uncertainty --steps huge-int": _BOUNDS,
    "sweep uncertainty --grid huge-int": _BOUNDS,
    "walk-learn --steps huge-int": _NAMES,
    "walk --keep huge-int": _ODD,
    "walk --max-memory non-finite": _ODD,
    "optimise-gait --max-memory non-finite": _ODD,
    "analyse --max-memory non-finite": _ODD,
    "learn --max-memory non-finite": _ODD,
    "walk-learn --max-memory non-finite": _ODD,
    "sweep gains --out surrogate": _ODD,
    "sweep walk-gains --out surrogate": _ODD,
    "sweep uncertainty --out surrogate": _ODD,
    "reproduce --out symlink-loop": _ODD,
    "optimise-gait --param huge-int": _EXTREME,
    "sweep walk-gains --param extreme-float": _EXTREME,
    "sweep walk-gains --feedback-gains extreme-float": _EXTREME,
    "analyse --kp extreme-float": _EXTREME,
    "analyse --kd extreme-float": _EXTREME,
    "analyse --ki extreme-float": _EXTREME,
    "plot-sweep --out odd-extension": _PLOT,
    "plot-sweep --x empty": _PLOT,
    "plot-sweep --y empty": _PLOT,
    "plot-sweep --z empty": _PLOT,
    "plot-sweep --out user-file": _PLOT_OUT,
    "plot-sweep --out user-dir": _PLOT_OUT,
    "plot-sweep --out symlink-loop": _PLOT_OUT,
    "sweep gains --sample-time non-finite": _NEW_FLOAT,
    # -- test_file_fuzz.py ------------------------------------------------------------
    "journal no-status": _JOURNAL,
    "journal huge-point": f"{_JOURNAL}; {_POINT}",
    "journal unknown-status": _JOURNAL,
    "store huge-point": _POINT,
    "manifest truncate": _MANIFEST,
    "manifest flip": _MANIFEST,
    "manifest other-kind": _MANIFEST,
    "manifest format": _MANIFEST,
    "manifest no-models": _MANIFEST,
    "gait huge-iterations": _GAIT_INT,
    "gait changed between two runs in one process": _CACHE,
}
