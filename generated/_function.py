"""One generated function as numpy in, numpy out: argument checks, parameters, batching.

:class:`ModelFunction` checks its arrays (real dtypes, shapes ``(n,)`` or ``(N, n)``) and the
model's parameters (:class:`ParameterInfo`: name, range, finiteness), then calls the back end
once for one item or once for a whole batch.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from .errors import InputError

if TYPE_CHECKING:
    from ._model import Model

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


@dataclass(frozen=True)
class ParameterInfo:
    """A parameter of a generated model: name, default, range, unit, description."""

    name: str
    default: float
    lower: float
    upper: float
    lower_open: bool
    upper_open: bool
    unit: str
    description: str

    @classmethod
    def from_manifest(cls, d: dict) -> ParameterInfo:
        """The parameter of a manifest entry (``None`` bounds are infinite)."""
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
        """The admissible range as text, e.g. ``> 0`` (``any finite value`` if unbounded)."""
        parts = []
        if self.lower > -math.inf:
            parts.append(f"{'>' if self.lower_open else '>='} {self.lower:g}")
        if self.upper < math.inf:
            parts.append(f"{'<' if self.upper_open else '<='} {self.upper:g}")
        return " and ".join(parts) or "any finite value"

    def check(self, model: str, value) -> float:
        # float() would quietly turn True into 1.0 and complex numpy scalars into their real part.
        """``value`` as a float, or an :class:`InputError` naming the model and the range."""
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

    def __init__(self, model: Model, name: str, spec: dict):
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
        args = ", ".join(f"{n}[{s}]" for n, s in zip(self.arg_names, self._in_sizes, strict=False))
        outs_txt = ", ".join(
            f"{n}{list(s)}" for n, s in zip(self.output_names, self._out_shapes, strict=False)
        )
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
    def _shape_out(flat: np.ndarray, shape, kind: str, n: int | None):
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
                for f, s, k in zip(flat, self._out_shapes, self._out_kinds, strict=False)
            ]
            return outs[0] if len(outs) == 1 else tuple(outs)
        return self._call_general(arrays, pvec)

    def _call_general(self, arrays, pvec):
        # Only (N, n) arrays set the batch length N. A 1-D array of length N != 1 is read as N
        # scalars for a size-1 argument next to them (e.g. one step h per item); alone, it is
        # a wrong shape, never a batch: pendulum.dynamics(x, [0, 0]) must not mean two calls.
        n, first = None, None
        for arr, size, name in zip(arrays, self._in_sizes, self.arg_names, strict=False):
            if arr.ndim == 2 and arr.shape[1] == size and arr.shape[0] > 0:
                if n is not None and arr.shape[0] != n:
                    rows = arr.shape[0]
                    raise InputError(
                        f"{self._where}: batched arguments disagree in length ({n} vs "
                        f"{rows}): {first!r} has {n} rows, {name!r} has {rows}"
                    )
                n, first = arr.shape[0], name
        checked, batched = [], []
        for arr, size, name in zip(arrays, self._in_sizes, self.arg_names, strict=False):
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
            self._shape_out(f, s, k, n)
            for f, s, k in zip(flat, self._out_shapes, self._out_kinds, strict=False)
        ]
        return outs[0] if len(outs) == 1 else tuple(outs)

    def _refuse(self, args) -> list:
        """Raise the ``ValueError`` of the first argument that is not an array of real numbers."""
        return [_as_real(a, self._where, n) for a, n in zip(args, self.arg_names, strict=False)]

    def _shape_error(self, name: str, size: int, shape: tuple, n: int | None) -> str:
        want = f"({size},) or (N, {size})"
        if size == 1:
            want += " (a batch of scalars is (N, 1))" if n is None else f" or ({n},) to match"
        return f"{self._where}: argument {name!r} must have shape {want}, got {shape}"
