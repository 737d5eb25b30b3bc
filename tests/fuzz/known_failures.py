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

KNOWN: dict[str, str] = {}
