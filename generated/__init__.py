"""Generated, compiled dynamics: ``from generated import compass_gait``.

Each model is a :class:`~generated._model.Model` built from ``manifest.json``; its functions
take numpy arrays and the model's parameters as keywords::

    from generated import compass_gait
    dx = compass_gait.dynamics([0.2, -0.4, -0.8, 2.1], [0.0, 0.0], slope=-0.05)

Nothing here imports SymPy: the C sources are committed, and compiled on first use into a
cache (see :mod:`generated._build`). Without a working compiler or a usable cache, the models
fall back to CasADi's own evaluator (same numbers, slower) with one warning.
"""

from __future__ import annotations

import json
from pathlib import Path

from . import _workspace
from ._build import BuildError, CacheUnavailable, CompilerMissing
from ._model import Model, ModelFunction, ParameterInfo, StaleGeneratedCode
from .errors import InputError
from .protocol import LearnDefaults, LinearPlant, WalkerModel

HERE = Path(__file__).resolve().parent
MANIFEST_PATH = HERE / "manifest.json"
_models: dict = {}


MANIFEST_FORMAT = 1  # symbolic/codegen.py writes it


def manifest() -> dict:
    """The parsed ``manifest.json``: ``{"format", "default_model", "models": {name: entry}}``.

    Raises
    ------
    InputError
        One line naming the file, if it cannot be read or is not a manifest of this format
        (a damaged installation: reinstall, or ``make regenerate`` in a checkout).
    """
    try:
        data = json.loads(MANIFEST_PATH.read_bytes().decode("utf-8"))
    except OSError as exc:
        raise _damaged(f"cannot be read ({exc.strerror or exc})") from None
    except (UnicodeDecodeError, ValueError) as exc:  # JSONDecodeError is a ValueError
        raise _damaged(f"is not JSON ({exc})") from None
    if not isinstance(data, dict) or data.get("format") != MANIFEST_FORMAT:
        found = data.get("format") if isinstance(data, dict) else type(data).__name__
        raise _damaged(f"is not a manifest of format {MANIFEST_FORMAT} (found {found!r})")
    models = data.get("models")
    if (
        not isinstance(models, dict)
        or not models
        or not all(isinstance(v, dict) for v in models.values())
    ):
        raise _damaged("has no table of models")
    return data


def _damaged(why: str) -> InputError:
    return InputError(
        f"the generated models' manifest {MANIFEST_PATH} {why}; reinstall the package, "
        f"or run `make regenerate` in a checkout"
    )


MODEL_NAMES = tuple(manifest()["models"])


def default_model() -> str:
    """The model used when none is named (declared in ``symbolic.models``, in the manifest)."""
    return manifest().get("default_model", MODEL_NAMES[0])


def get(name: str) -> Model:
    """The generated model ``name`` (one shared instance per process).

    Besides a shipped model's name, ``name`` may be a user's model file: ``FILE.py``,
    ``FILE.py:NAME`` or a bare name on ``$ILC_MODEL_PATH`` (see :mod:`generated._workspace`).
    """
    if name not in _models:
        entries = manifest()["models"]
        if name not in entries:
            if _workspace.is_spec(name):
                return _workspace.load(name)
            raise InputError(
                f"unknown model {name!r}; generated models: {', '.join(entries)} "
                f"(or a model file FILE.py[:NAME], or NAME.py on ${_workspace.ENV_PATH})"
            )
        try:
            _models[name] = Model(name, entries[name], HERE)
        except InputError:
            raise
        except (KeyError, TypeError, ValueError, AttributeError) as exc:
            raise _damaged(
                f"has a damaged entry for {name!r} ({type(exc).__name__}: {exc})"
            ) from None
    return _models[name]


def __getattr__(name: str):
    if name in MODEL_NAMES:
        return get(name)
    raise AttributeError(
        f"module 'generated' has no attribute {name!r}; models: {', '.join(MODEL_NAMES)}"
    )


def __dir__():
    return sorted(list(globals()) + list(MODEL_NAMES))


__all__ = [
    "get",
    "default_model",
    "manifest",
    "LearnDefaults",
    "LinearPlant",
    "WalkerModel",
    "Model",
    "ModelFunction",
    "ParameterInfo",
    "MODEL_NAMES",
    "BuildError",
    "CacheUnavailable",
    "CompilerMissing",
    "StaleGeneratedCode",
]
