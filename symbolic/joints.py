"""Joint elements of a declaration: torsional springs, viscous dampers, a potential term.

A :class:`Spring` or :class:`Damper` acts across a *joint angle*: a coordinate, or a linear
combination of coordinates with constant coefficients (the relative angle ``q2 - q1`` of
two absolute link angles, or a relative coordinate itself). Stiffness, rest angle and
damping coefficient are expressions of the model's parameters, or a parameter's name.

* A spring adds ``k/2 (angle - rest)^2`` to the potential energy ``V`` (so to ``G = dV/dq``
  and to the energy function).
* A damper adds the generalised force ``-c (d angle/dt) (d angle/dq)^T``: with the angle's
  constant gradient ``a = d angle/dq``, the damping matrix gains ``c a a^T``.

:func:`check_elements` turns every mistake into one ``ValueError`` line naming the field.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import sympy as sp

Value = sp.Expr | str | float | int


@dataclass(frozen=True)
class Spring:
    """A linear torsional spring: potential ``stiffness/2 (angle - rest)^2``.

    ``angle`` is a coordinate (symbol or name) or a linear combination of coordinates;
    ``stiffness`` and ``rest`` are parameter names or expressions of the parameters.
    """

    angle: Value
    stiffness: Value
    rest: Value = 0
    name: str = "spring"


@dataclass(frozen=True)
class Damper:
    """A linear viscous damper: torque ``-coefficient * d(angle)/dt`` across ``angle``.

    ``angle`` as for :class:`Spring`; ``coefficient`` a parameter name or an expression of
    the parameters.
    """

    angle: Value
    coefficient: Value
    name: str = "damper"


def _number(value) -> sp.Expr:
    """An exact SymPy number (a float as its exact binary fraction)."""
    return sp.Rational(value) if isinstance(value, float) else sp.Integer(value)


def parameter_value(value: Value, params: dict, where: str) -> sp.Expr:
    """``value`` as an expression of the parameters ``params`` (name to symbol).

    Raises ``ValueError`` naming ``where`` for an unknown name or a foreign symbol.
    """
    if isinstance(value, str):
        if value not in params:
            raise ValueError(f"{where} names unknown parameter {value!r}")
        return params[value]
    if isinstance(value, bool) or not isinstance(value, int | float | sp.Basic):
        raise ValueError(f"{where} must be a parameter name or an expression, got {value!r}")
    expr = _number(value) if isinstance(value, int | float) else value
    unknown = expr.free_symbols - set(params.values())
    if unknown:
        raise ValueError(f"{where} uses symbols that are not parameters {_names(unknown)}")
    return expr


def joint_angle(value: Value, coordinates: Sequence[sp.Symbol], where: str) -> sp.Expr:
    """``value`` as a linear combination of ``coordinates`` with constant coefficients."""
    by_name = {str(c): c for c in coordinates}
    if isinstance(value, str):
        if value not in by_name:
            raise ValueError(f"{where} names unknown coordinate {value!r}")
        return by_name[value]
    if not isinstance(value, sp.Expr):
        raise ValueError(f"{where} must be a coordinate or an expression, got {value!r}")
    unknown = value.free_symbols - set(coordinates)
    if unknown:
        raise ValueError(f"{where} uses symbols that are not coordinates {_names(unknown)}")
    gradient = [value.diff(c) for c in coordinates]
    if not any(gradient) or any(g.free_symbols for g in gradient):
        raise ValueError(f"{where} must be a linear combination of coordinates, got {value}")
    return value


def _names(symbols) -> list[str]:
    return sorted(map(str, symbols))


def _where(model: str, element, field: str) -> str:
    kind = type(element).__name__.lower()
    return f"model {model}: {kind} {element.name!r}: {field}"


def check_elements(model: str, coordinates, parameters, springs, dampers, potential) -> None:
    """Raise ``ValueError`` (one line naming the field) for a bad spring, damper or potential.

    ``coordinates`` are the coordinate symbols, ``parameters`` the
    :class:`~symbolic.mechanism.Parameter` declarations.
    """
    for kind, elements in ((Spring, springs), (Damper, dampers)):
        label = kind.__name__.lower()
        for element in elements:
            if not isinstance(element, kind):
                raise ValueError(f"model {model}: {label}s: {element!r} is not a {kind.__name__}")
        names = [e.name for e in elements]
        if len(set(names)) != len(names):
            raise ValueError(f"model {model}: {label} names must be distinct: {names}")
    for s in springs:
        spring_potential(s, coordinates, parameters, model)
    for d in dampers:
        damper_matrix(d, coordinates, parameters, model)
    if potential is not None:
        if not isinstance(potential, sp.Expr):
            raise ValueError(f"model {model}: potential must be a SymPy expression")
        known = set(coordinates) | {p.symbol for p in parameters}
        unknown = potential.free_symbols - known
        if unknown:
            raise ValueError(f"model {model}: potential uses undeclared symbols {_names(unknown)}")


def spring_potential(spring: Spring, coordinates, parameters, model: str = "") -> sp.Expr:
    """The spring's potential energy ``k/2 (angle - rest)^2``."""
    params = {p.name: p.symbol for p in parameters}
    angle = joint_angle(spring.angle, coordinates, _where(model, spring, "angle"))
    k = parameter_value(spring.stiffness, params, _where(model, spring, "stiffness"))
    rest = parameter_value(spring.rest, params, _where(model, spring, "rest"))
    return k * (angle - rest) ** 2 / 2


def damper_matrix(damper: Damper, coordinates, parameters, model: str = "") -> sp.Matrix:
    """The damper's ``(n, n)`` contribution ``c a a^T`` to the damping matrix."""
    params = {p.name: p.symbol for p in parameters}
    angle = joint_angle(damper.angle, coordinates, _where(model, damper, "angle"))
    c = parameter_value(damper.coefficient, params, _where(model, damper, "coefficient"))
    a = sp.Matrix([angle.diff(q) for q in coordinates])
    return c * a * a.T
