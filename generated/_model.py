"""Numpy-in, numpy-out access to one generated model.

``Model`` reads its entry of ``manifest.json``; the first call of any function loads the
compiled library (building it if needed), or CasADi's evaluator when no C compiler exists.
Every function accepts the model's parameters as keyword arguments, checked by name, range
and finiteness. Passing ``(N, n)`` arrays instead of ``(n,)`` vectors evaluates the function
for ``N`` items in one compiled loop; a 1-D array stands for ``N`` scalars only for a size-1
argument, and only next to an ``(N, n)`` argument that sets ``N``. Inputs must be real
numbers (float or integer arrays): booleans, complex numbers, ``None`` and strings are refused.
"""

from __future__ import annotations

import hashlib
import math
import threading
from dataclasses import dataclass
from pathlib import Path
from typing import Dict, List, Optional, Tuple

import numpy as np

from . import _build
from ._backends import CasadiFunction, CFunction, CLibrary
from .errors import InputError

WALKING_FUNCTIONS = ("guard", "impact", "reset_matrix")
_REAL_KINDS = "fiu"  # numpy dtype kinds accepted as inputs: float, signed and unsigned int
_KIND_TEXT = {
    "b": "booleans",
    "c": "complex numbers",
    "O": "Python objects (e.g. None)",
    "U": "strings",
    "S": "bytes",
}


def _as_real(value, where: str, name: str) -> np.ndarray:
    """``value`` as an array of real numbers, or a one-line ``ValueError`` naming ``name``."""
    try:
        arr = np.asarray(value)
    except ValueError:  # ragged nested lists
        raise InputError(
            f"{where}: argument {name!r} is not a rectangular array of numbers"
        ) from None
    if arr.dtype.kind not in _REAL_KINDS:
        got = _KIND_TEXT.get(arr.dtype.kind, f"dtype {arr.dtype}")
        raise InputError(
            f"{where}: argument {name!r} must hold real numbers (float or int), got {got}"
        )
    return arr


class StaleGeneratedCode(RuntimeError):
    """A committed generated file does not match the manifest (edited or half-regenerated)."""


@dataclass(frozen=True)
class ParameterInfo:
    name: str
    default: float
    lower: float
    upper: float
    lower_open: bool
    upper_open: bool
    unit: str
    description: str

    @classmethod
    def from_manifest(cls, d: Dict) -> "ParameterInfo":
        lower = -math.inf if d["lower"] is None else d["lower"]
        upper = math.inf if d["upper"] is None else d["upper"]
        return cls(
            d["name"],
            d["default"],
            lower,
            upper,
            d["lower_open"],
            d["upper_open"],
            d["unit"],
            d["description"],
        )

    def range_text(self) -> str:
        parts = []
        if self.lower > -math.inf:
            parts.append(f"{'>' if self.lower_open else '>='} {self.lower:g}")
        if self.upper < math.inf:
            parts.append(f"{'<' if self.upper_open else '<='} {self.upper:g}")
        return " and ".join(parts) or "any finite value"

    def check(self, model: str, value) -> float:
        # float() would quietly turn True into 1.0 and complex numpy scalars into their real part.
        if isinstance(value, (bool, np.bool_, complex, np.complexfloating)):
            raise InputError(f"{model}: parameter {self.name} must be a real number, got {value!r}")
        try:
            v = float(value)
        except (TypeError, ValueError):
            raise InputError(
                f"{model}: parameter {self.name} must be a real number, got {value!r}"
            ) from None
        if not math.isfinite(v):
            raise InputError(f"{model}: parameter {self.name} must be finite, got {v}")
        above = v > self.lower if self.lower_open else v >= self.lower
        below = v < self.upper if self.upper_open else v <= self.upper
        if not (above and below):
            raise InputError(
                f"{model}: parameter {self.name} = {v:g} is out of range "
                f"(must be {self.range_text()})"
            )
        return v


class ModelFunction:
    """One generated function; call it with arrays and optional parameter keywords."""

    def __init__(self, model: "Model", name: str, spec: Dict):
        self.model, self.name = model, name
        ins, outs = spec["inputs"][:-1], spec["outputs"]  # the last input is the parameter vector
        self.arg_names = [i["name"] for i in ins]
        self._in_sizes = [i["shape"][0] * i["shape"][1] for i in ins]
        self._out_shapes = [tuple(o["shape"]) for o in outs]
        self._out_kinds = [o["kind"] for o in outs]
        self.output_names = [o["name"] for o in outs]
        self._single_shapes = tuple((n,) for n in self._in_sizes)
        self._single_vector_out = self._out_kinds == ["vector"]
        self._impl = None
        self._where = f"{model.name}.{name}"
        args = ", ".join(f"{n}[{s}]" for n, s in zip(self.arg_names, self._in_sizes))
        outs_txt = ", ".join(f"{n}{list(s)}" for n, s in zip(self.output_names, self._out_shapes))
        self.__doc__ = f"{model.name}.{name}({args}{', ' if args else ''}**params) -> {outs_txt}"

    def __repr__(self):
        return f"<generated function {self.__doc__}>"

    def _backend(self):
        if self._impl is None:
            self._impl = self.model._make_backend(
                self.name,
                self._in_sizes + [len(self.model.parameters)],
                [r * c for r, c in self._out_shapes],
            )
        return self._impl

    @staticmethod
    def _shape_out(flat: np.ndarray, shape, kind: str, n: Optional[int]):
        """Flat column-major output -> float, ``(r,)`` vector or ``(r, c)`` matrix.

        Batched: with a leading ``n``.
        """
        r, c = shape
        if kind == "scalar":
            return float(flat[0]) if n is None else flat[:, 0]
        if kind == "vector":
            return flat
        return flat.reshape(c, r).T if n is None else flat.reshape(n, c, r).transpose(0, 2, 1)

    def __call__(self, *args, **params):
        pvec = self.model.param_vector(**params) if params else self.model._default_vec
        if len(args) != len(self._in_sizes):
            raise InputError(
                f"{self.model.name}.{self.name} takes {len(self._in_sizes)} array argument(s) "
                f"({', '.join(self.arg_names) or 'none'}), got {len(args)}"
            )
        try:
            arrays = [np.asarray(a) for a in args]
        except ValueError:  # ragged lists: find and name the argument
            arrays = self._refuse(args)
        for a in arrays:  # np.asarray(a, dtype=float) would take True, None and 1j: check kinds
            if a.dtype.kind not in _REAL_KINDS:
                self._refuse(arrays)
        if tuple(a.shape for a in arrays) == self._single_shapes:  # the common, fast case
            flat = (self._impl or self._backend()).single(arrays + [pvec])
            if self._single_vector_out:
                return flat[0]
            outs = [
                self._shape_out(f, s, k, None)
                for f, s, k in zip(flat, self._out_shapes, self._out_kinds)
            ]
            return outs[0] if len(outs) == 1 else tuple(outs)
        return self._call_general(arrays, pvec)

    def _call_general(self, arrays, pvec):
        # Only (N, n) arrays set the batch length N. A 1-D array of length N != 1 is read as N
        # scalars for a size-1 argument next to them (e.g. one step h per item); alone, it is
        # a wrong shape, never a batch: pendulum.dynamics(x, [0, 0]) must not mean two calls.
        n, first = None, None
        for arr, size, name in zip(arrays, self._in_sizes, self.arg_names):
            if arr.ndim == 2 and arr.shape[1] == size and arr.shape[0] > 0:
                if n is not None and arr.shape[0] != n:
                    rows = arr.shape[0]
                    raise InputError(
                        f"{self._where}: batched arguments disagree in length ({n} vs "
                        f"{rows}): {first!r} has {n} rows, {name!r} has {rows}"
                    )
                n, first = arr.shape[0], name
        checked, batched = [], []
        for arr, size, name in zip(arrays, self._in_sizes, self.arg_names):
            if arr.shape == (size,) or (size == 1 and arr.ndim == 0):
                checked.append(arr.reshape(size))
                batched.append(False)
            elif arr.ndim == 2 and arr.shape[1] == size and arr.shape[0] > 0:
                checked.append(arr)
                batched.append(True)
            elif size == 1 and arr.ndim == 1 and n is not None and arr.shape[0] == n:
                checked.append(arr.reshape(n, 1))
                batched.append(True)
            else:
                raise InputError(self._shape_error(name, size, arr.shape, n))
        impl = self._impl or self._backend()
        if n is None:
            flat = impl.single(checked + [pvec])
        else:
            flat = impl.batch(checked + [pvec], batched + [False], n)
        outs = [
            self._shape_out(f, s, k, n) for f, s, k in zip(flat, self._out_shapes, self._out_kinds)
        ]
        return outs[0] if len(outs) == 1 else tuple(outs)

    def _refuse(self, args) -> list:
        """Raise the ``ValueError`` of the first argument that is not an array of real numbers."""
        return [_as_real(a, self._where, n) for a, n in zip(args, self.arg_names)]

    def _shape_error(self, name: str, size: int, shape: tuple, n: Optional[int]) -> str:
        want = f"({size},) or (N, {size})"
        if size == 1:
            want += " (a batch of scalars is (N, 1))" if n is None else f" or ({n},) to match"
        return f"{self._where}: argument {name!r} must have shape {want}, got {shape}"


class Model:
    """A generated model: its parameters, state layout and compiled functions."""

    def __init__(self, name: str, entry: Dict, directory: Path):
        self.name, self._entry, self._dir = name, entry, Path(directory)
        self.description = entry["description"]
        self.coordinates: Tuple[str, ...] = tuple(entry["coordinates"])
        self.state_names: Tuple[str, ...] = tuple(entry["state"])
        self.input_names: Tuple[str, ...] = tuple(entry["inputs"])
        self.is_walker: bool = entry["walking"]
        self.parameters: Tuple[ParameterInfo, ...] = tuple(
            ParameterInfo.from_manifest(p) for p in entry["parameters"]
        )
        self._param_index = {p.name: i for i, p in enumerate(self.parameters)}
        self._default_vec = np.array([p.default for p in self.parameters])
        self._default_vec.setflags(write=False)
        self.function_names: Tuple[str, ...] = tuple(entry["functions"])
        self._lock = threading.Lock()
        self._library = None
        self.backend: Optional[str] = None  # "c" or "casadi" once loaded
        for fname, spec in entry["functions"].items():
            setattr(self, fname, ModelFunction(self, fname, spec))

    def __repr__(self):
        return f"<generated model {self.name}: {self.description}>"

    def __getattr__(self, item):
        if item in WALKING_FUNCTIONS:
            raise AttributeError(f"model {self.name!r} declares no contacts, so it has no {item}()")
        raise AttributeError(
            f"model {self.name!r} has no function {item!r}; "
            f"it has: {', '.join(self.function_names)}"
        )

    @property
    def n_q(self) -> int:
        return len(self.coordinates)

    @property
    def n_x(self) -> int:
        return len(self.state_names)

    @property
    def n_u(self) -> int:
        return len(self.input_names)

    @property
    def defaults(self) -> Dict[str, float]:
        return {p.name: p.default for p in self.parameters}

    def params(self, **overrides) -> Dict[str, float]:
        """All parameters, defaults overridden by ``overrides`` (validated)."""
        vec = self.param_vector(**overrides)
        return {p.name: float(v) for p, v in zip(self.parameters, vec)}

    def param_vector(self, **overrides) -> np.ndarray:
        """The parameter vector in manifest order; raises ``ValueError`` on bad names or values."""
        if not overrides:
            return self._default_vec
        vec = self._default_vec.copy()
        for key, value in overrides.items():
            i = self._param_index.get(key)
            if i is None:
                raise InputError(
                    f"{self.name}: unknown parameter {key!r}; known: "
                    f"{', '.join(p.name for p in self.parameters)}"
                )
            vec[i] = self.parameters[i].check(self.name, value)
        return vec

    # -- loading -------------------------------------------------------------------------
    def _verified(self, file_key: str, sha_key: str) -> Path:
        path = self._dir / self._entry[file_key]
        want = self._entry[sha_key]
        try:
            got = hashlib.sha256(path.read_bytes()).hexdigest()
        except OSError as exc:
            raise StaleGeneratedCode(f"{path} is missing ({exc}); run `make regenerate`") from None
        if got != want:
            raise StaleGeneratedCode(
                f"{path} does not match manifest.json (edited, or regenerated only in part); "
                "run `make regenerate`"
            )
        return path

    def _load_library(self) -> Optional[CLibrary]:
        """The compiled library, or ``None`` (one warning per process) to use CasADi instead.

        A missing or failing compiler, an unusable cache, or a library that will not load
        even after a rebuild all fall back to CasADi's evaluator: same numbers, slower.
        """
        c_path = self._verified("c_source", "c_sha256")
        try:
            lib, key = _build.ensure_library(self.name, c_path)
            try:
                return CLibrary(lib, key)
            except (OSError, AttributeError):
                # Passed the checks but will not load, or was built for another key: rebuild once.
                lib, key = _build.ensure_library(self.name, c_path, force=True)
                return CLibrary(lib, key)
        except (
            _build.CompilerMissing,
            _build.BuildError,
            _build.CacheUnavailable,
            OSError,
            AttributeError,
        ) as exc:
            advice = (
                "Set ILC_CACHE_DIR to a writable directory."
                if isinstance(exc, _build.CacheUnavailable)
                else "Install a working C compiler (e.g. gcc) or set CC."
            )
            _build.warn_once(
                "casadi fallback",
                f"{exc}: generated models fall back to CasADi's own "
                f"evaluator (same numbers, much slower). {advice}",
            )
            return None

    def casadi_function(self, fname: str):
        """The CasADi ``Function`` behind ``fname``, deserialised from ``<model>.casadi``."""
        import casadi as ca

        if fname not in self.function_names:
            raise InputError(f"model {self.name!r} has no function {fname!r}")
        text = self._verified("serialized", "serialized_sha256").read_text()
        for line in text.splitlines():
            name, _, payload = line.partition("\t")
            if name == fname:
                return ca.Function.deserialize(payload)
        raise StaleGeneratedCode(f"{self.name}.casadi lacks {fname}; run `make regenerate`")

    def _make_backend(self, fname: str, in_sizes: List[int], out_sizes: List[int]):
        with self._lock:
            if self.backend is None:
                self._library = self._load_library()
                self.backend = "c" if self._library is not None else "casadi"
            if self._library is not None:
                return CFunction(self._library, fname, in_sizes, out_sizes)
            return CasadiFunction(self.casadi_function(fname), in_sizes, out_sizes)

    def load(self) -> str:
        """Load (and if needed compile) the library now; returns the back end in use."""
        self.dynamics._backend()
        return self.backend

    # -- rollouts ------------------------------------------------------------------------
    def rollout(self, x0, u, h: float, n_steps: int, **params) -> np.ndarray:
        """``n_steps`` fixed RK4 steps of size ``h`` in one compiled call.

        ``u`` is one input vector held throughout, or an ``(n_steps, n_u)`` array with one
        input per step. Returns the ``(n_steps + 1, n_x)`` trajectory including ``x0``.
        """
        x0, u, stride, h, n_steps = self._check_rollout(x0, u, h, n_steps)
        return self.rk4_step._backend().rollout(
            x0, u, stride, h, self.param_vector(**params), n_steps
        )

    def _check_rollout(self, x0, u, h, n_steps, constant_u=False, name="rollout"):
        if not isinstance(n_steps, (int, np.integer)) or isinstance(n_steps, bool) or n_steps < 1:
            raise InputError(
                f"{self.name}.{name}: n_steps must be a positive integer, got {n_steps!r}"
            )
        where = f"{self.name}.{name}"
        x0 = np.asarray(_as_real(x0, where, "x0"), dtype=float)
        if x0.shape != (self.n_x,):
            raise InputError(
                f"{self.name}.{name}: x0 must have shape ({self.n_x},), got {x0.shape}"
            )
        u = np.asarray(_as_real(u, where, "u"), dtype=float)
        if u.shape == (self.n_u,):
            stride = 0
        elif u.shape == (n_steps, self.n_u) and not constant_u:
            stride = self.n_u
        else:
            allowed = (
                f"({self.n_u},)" if constant_u else f"({self.n_u},) or ({n_steps}, {self.n_u})"
            )
            raise InputError(f"{self.name}.{name}: u must have shape {allowed}, got {u.shape}")
        h_arr = _as_real(h, where, "h")
        if h_arr.size != 1:
            raise InputError(f"{where}: step h must be one number, got shape {h_arr.shape}")
        h = float(h_arr.reshape(()))
        if not (math.isfinite(h) and h > 0):
            raise InputError(f"{self.name}.{name}: step h must be positive and finite, got {h}")
        return x0, u, stride, h, int(n_steps)

    def rollout_sens(self, x0, u, h: float, n_steps: int, **params):
        """Like :meth:`rollout` for a constant ``u``, also returning the sensitivities.

        Returns ``(trajectory, Phi, Gamma)`` with ``Phi = dx_N/dx_0`` (``n_x x n_x``) and
        ``Gamma = dx_N/du`` (``n_x x n_u``), chained step by step in compiled code.
        """
        x0, u, _, h, n_steps = self._check_rollout(x0, u, h, n_steps, True, "rollout_sens")
        return self.rk4_step_sens._backend().rollout_sens(
            x0, u, h, self.param_vector(**params), n_steps
        )

    def walk_segment(
        self, x0, u, h: float, n_steps: int, min_step: float, min_hip: float, **params
    ):
        """RK4 steps from ``x0`` under constant ``u`` until the first walking event (walkers only).

        After every step the compiled loop evaluates ``walk_monitor`` (guard height, swing-foot
        x, hip height) and stops at: 1 a heel strike in the last interval (guard falls from
        above zero to at most zero, the foot more than ``min_step`` ahead at both ends), 2 the
        hip below ``min_hip``, 3 the hip on the ground line, 4 a non-finite state; 0 means no
        event in ``n_steps``. Returns ``(trajectory, monitor_values, event)``, both cut at the
        event.
        """
        if not self.is_walker:
            raise AttributeError(
                f"model {self.name!r} declares no contacts, so it has no walk_segment()"
            )
        x0, u, _, h, n_steps = self._check_rollout(x0, u, h, n_steps, True, "walk_segment")
        step, monitor = self.rk4_step._backend(), self.walk_monitor._backend()
        return step.walk_segment(
            monitor, x0, u, h, self.param_vector(**params), n_steps, float(min_step), float(min_hip)
        )
