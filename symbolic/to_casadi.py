"""Conversion of SymPy expressions to CasADi ``SX`` graphs.

The walk is memoised on SymPy sub-expressions, so a sub-expression shared in SymPy becomes
one shared ``SX`` node (and one temporary in the generated C). SymPy keeps the arguments of
``Add``/``Mul`` in a canonical order, which makes the generated code deterministic.
"""

from __future__ import annotations

import casadi as ca
import sympy as sp

_UNARY = {
    sp.sin: ca.sin,
    sp.cos: ca.cos,
    sp.tan: ca.tan,
    sp.exp: ca.exp,
    sp.log: ca.log,
    sp.Abs: ca.fabs,
    sp.asin: ca.asin,
    sp.acos: ca.acos,
    sp.atan: ca.atan,
    sp.sinh: ca.sinh,
    sp.cosh: ca.cosh,
    sp.tanh: ca.tanh,
}


class SympyToCasadi:
    """Converts expressions over a fixed set of symbols; reuse one instance per model."""

    def __init__(self, mapping: dict):
        self._memo = dict(mapping)

    def __call__(self, expr):
        if isinstance(expr, sp.MatrixBase):
            rows, cols = expr.shape
            out = ca.SX(rows, cols)
            for i in range(rows):
                for j in range(cols):
                    out[i, j] = self(expr[i, j])
            return ca.densify(out)
        return self._convert(sp.sympify(expr))

    def _convert(self, e):
        hit = self._memo.get(e)
        if hit is not None:
            return hit
        out = self._convert_new(e)
        self._memo[e] = out
        return out

    def _convert_new(self, e):
        """The CasADi expression of ``e`` (its arguments converted first, memoised)."""
        if e.is_Number or e is sp.pi or isinstance(e, sp.Symbol):
            return _atom(e)
        args = [self._convert(a) for a in e.args]
        if isinstance(e, (sp.Add, sp.Mul)):
            total = args[0]
            for a in args[1:]:
                total = total + a if isinstance(e, sp.Add) else total * a
            return total
        if isinstance(e, sp.Pow):
            return _power(e.args[1], args)
        for sym_fn, ca_fn in _UNARY.items():
            if isinstance(e, sym_fn):
                return ca_fn(args[0])
        raise NotImplementedError(f"cannot convert {type(e).__name__} ({e}) to CasADi")


def _atom(e):
    """A number, pi or (an error) a symbol missing from the mapping."""
    if isinstance(e, sp.Symbol):
        raise ValueError(f"symbol {e} has no CasADi counterpart (undeclared?)")
    return ca.SX(float(e))


def _power(expo, args):
    """``base ** expo`` with the square root, reciprocal and square spelled out."""
    if expo == sp.Rational(1, 2):
        return ca.sqrt(args[0])
    if expo == -1:
        return 1 / args[0]
    if expo.is_Integer and int(expo) == 2:
        return args[0] * args[0]
    return args[0] ** args[1]
