"""Eigenvalue bookkeeping shared by the Poincare, learning and walking analyses."""

from __future__ import annotations

import numpy as np


def sort_by_modulus(values: np.ndarray) -> np.ndarray:
    """``values`` sorted by decreasing modulus (stable, so ties keep LAPACK's order)."""
    values = np.asarray(values)
    return values[np.argsort(-np.abs(values), kind="stable")]


def eigenvalues_by_modulus(matrix: np.ndarray) -> np.ndarray:
    """Eigenvalues of a square ``matrix``, largest modulus first."""
    return sort_by_modulus(np.linalg.eigvals(matrix))


def spectral_radius(matrix: np.ndarray) -> float:
    """``max |lambda_i|`` of a square ``matrix`` (0 for an empty one)."""
    matrix = np.asarray(matrix)
    return float(np.max(np.abs(np.linalg.eigvals(matrix)))) if matrix.size else 0.0


def complex_pairs(values) -> list[list[float]]:
    """Complex numbers as JSON-ready ``[re, im]`` pairs."""
    return [[float(np.real(v)), float(np.imag(v))] for v in np.ravel(values)]


def vector_json(v, tol: float = 1e-12):
    """A real vector as numbers; a genuinely complex one as ``[re, im]`` pairs."""
    v = np.asarray(v)
    if np.iscomplexobj(v) and v.size and np.abs(v.imag).max() > tol:
        return complex_pairs(v)
    return [float(x) for x in np.real(v)]
