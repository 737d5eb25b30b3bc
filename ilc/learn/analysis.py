"""Eigen-analysis of error operators, made trustworthy for (nearly) defective matrices.

Reset operators are block lower triangular with identical diagonal blocks: one eigenvalue
repeated ``M`` times in a single Jordan chain. Computed naively, such a cluster scatters in a
circle of radius about ``eps^(1/M)`` (1e-16^(1/40) ~ 0.4!). So:

* block-triangular operators take their eigenvalues from the diagonal blocks (exact);
* the dominant eigenvector is the null vector of ``T - lambda1 I`` by SVD, not LAPACK's ``eig``;
* the eigenvector-matrix condition number is reported (``inf``-like for a Jordan block);
* :func:`high_precision_eigenvalues` re-checks small cases with mpmath;
* :func:`transient_growth` gives ``max_k ||T^k||``: a spectral radius below 1 can hide large
  transients (Longman), which the singular-value bound ``||T||`` (Corollary 4.2) also shows.

Per-sample rates (Theorem 4.1): for a single-input reset operator ``T = lambda I + N``
(``N`` strictly lower triangular, commuting with ``lambda I``),
``T^k = sum_r C(k, r) lambda^(k-r) N^r``, so each component converges at a rate that starts
fast for the first sample and tends to ``|lambda|`` for all (docs/conventions.md, thesis note 8).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import scipy.linalg
from scipy.special import gammaln

from ilc.errors import InputError

# Entries beyond this overflow in products and squared norms; LAPACK then fails obscurely.
MAX_OPERATOR_ENTRY = 1e150


class OperatorNotFinite(InputError):
    """The error operator is not finite, or too large for its products: the gains are."""


def check_finite_operator(t: np.ndarray) -> None:
    """Refuse an operator that is not finite, or so large that its products overflow."""
    largest = float(np.max(np.abs(t))) if t.size else 0.0
    if not math.isfinite(largest) or largest > MAX_OPERATOR_ENTRY:
        raise OperatorNotFinite(
            f"the error operator is not finite (largest entry {largest:.3g}); "
            "are the gains too large?"
        )


def block_lower_triangular(t: np.ndarray, block: int) -> bool:
    """Whether ``t`` is exactly zero above its ``block x block`` diagonal blocks.

    Parameters
    ----------
    t : ndarray, shape (N, N)
        A square operator.
    block : int
        The block size (the input dimension ``p``); ``N`` must be a multiple of it.

    Returns
    -------
    bool
        False also when ``N`` is not a multiple of ``block``.
    """
    n = t.shape[0]
    if n % block:
        return False
    for i in range(0, n, block):
        if np.any(t[i : i + block, i + block :] != 0):
            return False
    return True


def eigenvalues(t: np.ndarray, block: int | None = None) -> np.ndarray:
    """All eigenvalues by decreasing modulus; exact from diagonal blocks when block triangular."""
    if block is not None and block_lower_triangular(t, block):
        eig = np.concatenate(
            [
                np.linalg.eigvals(t[i : i + block, i : i + block])
                for i in range(0, t.shape[0], block)
            ]
        )
    else:
        eig = np.linalg.eigvals(t)
    return eig[np.argsort(-np.abs(eig), kind="stable")]


def null_vector(t: np.ndarray, lam: complex) -> np.ndarray:
    """Unit vector spanning (numerically) the null space of ``T - lam I``."""
    _, _, vh = np.linalg.svd(t - lam * np.eye(t.shape[0]))
    v = vh[-1].conj()
    if np.allclose(v.imag, 0, atol=1e-12):
        v = v.real
    return v / np.linalg.norm(v)


def normalise_sign(v: np.ndarray, first_input: int) -> np.ndarray:
    """Unit 2-norm with the first input entry positive (the ``ilc analyse`` convention)."""
    v = v / np.linalg.norm(v)
    ref = v[first_input] if abs(v[first_input]) > 1e-14 else v[np.argmax(np.abs(v) > 1e-14)]
    return v * (np.conj(ref) / abs(ref)) if np.iscomplexobj(v) else v * np.sign(ref)


@dataclass
class SpectralReport:
    """What :func:`analyse` finds about an ``N x N`` error operator ``T``.

    Attributes
    ----------
    eigenvalues : ndarray, shape (N,)
        All eigenvalues, complex, by decreasing modulus (exact from the diagonal blocks when
        ``structured``).
    spectral_radius : float
        ``|lambda1|``: the asymptotic convergence rate per trial.
    sigma_max : float
        ``||T||_2``, the largest singular value: below 1, the error shrinks monotonically
        (Corollary 4.2).
    dominant_eigenvector : ndarray, shape (N,)
        Unit null vector of ``T - lambda1 I`` (by SVD), first input entry positive.
    second_ratio : float
        ``|lambda2 / lambda1|``, ``lambda2`` the largest eigenvalue of smaller modulus (1 if
        there is none, 0 if ``lambda1 = 0``): how fast the error aligns with the dominant mode.
    eigenvector_condition : float
        Condition number of LAPACK's eigenvector matrix (huge for a Jordan block).
    structured : bool
        Whether ``T`` is block lower triangular (see :func:`block_lower_triangular`).
    """

    eigenvalues: np.ndarray
    spectral_radius: float
    sigma_max: float
    dominant_eigenvector: np.ndarray
    second_ratio: float  # |lambda2 / lambda1|
    eigenvector_condition: float
    structured: bool

    def trials_to(self, tol: float) -> float:
        """Predicted trials for the error to shrink by ``tol`` at the spectral radius."""
        if self.spectral_radius >= 1.0:
            return math.inf
        return math.log(tol) / math.log(self.spectral_radius)

    def trials_to_align(self, tol: float) -> float:
        """Trials for the non-dominant modes to fall by ``tol`` relative to the dominant one."""
        if self.second_ratio >= 1.0 or self.second_ratio == 0.0:
            return math.inf if self.second_ratio >= 1.0 else 1.0
        return math.log(tol) / math.log(self.second_ratio)


def analyse(t: np.ndarray, block: int = 1, first_input: int = 0) -> SpectralReport:
    """Spectrum, norm bound and dominant mode of an error operator.

    Parameters
    ----------
    t : array_like, shape (N, N)
        The error operator: ``Mp x Mp`` (reset) or ``(n + Mp) x (n + Mp)`` (cyclic), as from
        :func:`ilc.learn.operators.input_error_operator`.
    block : int, optional
        The input dimension ``p`` (for the block-triangular test).
    first_input : int, optional
        Index of the first input entry in the operator's vector (``n`` for cyclic, 0 for
        reset); it fixes the sign of the dominant eigenvector.

    Returns
    -------
    SpectralReport

    Raises
    ------
    InputError
        If ``t`` is not finite or its entries are too large to multiply safely.
    """
    t = np.asarray(t, dtype=float)
    check_finite_operator(t)
    structured = block_lower_triangular(t, block)
    vals, vecs = np.linalg.eig(t)  # one decomposition: eigenvalues and the condition estimate
    eig = eigenvalues(t, block) if structured else vals[np.argsort(-np.abs(vals), kind="stable")]
    rho = float(np.abs(eig[0]))
    distinct = eig[np.abs(np.abs(eig) - rho) > 1e-9 * max(rho, 1.0)]
    lam2 = float(np.abs(distinct[0])) if distinct.size else rho
    cond = float(np.linalg.cond(vecs))
    v = normalise_sign(null_vector(t, eig[0]), first_input)
    return SpectralReport(
        eig, rho, float(np.linalg.norm(t, 2)), v, lam2 / rho if rho else 0.0, cond, structured
    )


def high_precision_eigenvalues(t: np.ndarray, dps: int = 60) -> np.ndarray:
    """Eigenvalues by mpmath at ``dps`` digits (small matrices only), by decreasing modulus."""
    import mpmath

    if t.shape[0] > 80:
        raise InputError("the mpmath check is for operators up to 80 x 80")
    with mpmath.workdps(dps):
        ev = mpmath.eig(mpmath.matrix(t.tolist()), left=False, right=False)
        out = np.array([complex(e) for e in ev])
    return out[np.argsort(-np.abs(out), kind="stable")]


# Below this many flops (n^3 per power) every power is taken exactly; above, powers are sampled.
_EVERY_POWER_FLOPS = 2e11


def transient_growth_method(n: int, max_power: int) -> str:
    """The method :func:`transient_growth` uses for an ``n x n`` operator: ``"every power"``
    (exact 2-norms of ``T^1..T^max_power``) or ``"sampled powers"`` (every power up to 16, then
    16 powers per octave, 2-norms by ARPACK)."""
    return "every power" if float(n) ** 3 * max_power <= _EVERY_POWER_FLOPS else "sampled powers"


def _spectral_norm(a: np.ndarray) -> float:
    if a.shape[0] <= 200:
        return float(np.linalg.norm(a, 2))
    from scipy.sparse.linalg import svds

    v0 = np.ones(min(a.shape)) / math.sqrt(min(a.shape))  # deterministic start
    return float(svds(a, k=1, v0=v0, return_singular_vectors=False, tol=1e-10)[0])


def transient_growth(
    t: np.ndarray, max_power: int = 5000, progress: Callable[[int, int], None] | None = None
) -> tuple:
    """The largest ``||T^k||_2`` over ``k = 1..max_power`` (stops once it decays far).

    Small operators take every power (:func:`transient_growth_method`). Large ones would cost
    ``max_power`` dense products and SVDs (minutes at ``M = 1500``), so there the maximum is
    taken over a sampled set: every power up to 16, then 16 evenly spaced powers per octave
    (``T^(k + d) = T^k T^d`` with ``d = 2^j / 16``), about ``16 log2(max_power)`` products.

    Parameters
    ----------
    t : array_like, shape (N, N)
        The error operator.
    max_power : int, optional
        The largest power considered.
    progress : callable, optional
        ``progress(done, total)``, called after each power evaluated.

    Returns
    -------
    max_norm : float
        ``max_k ||T^k||_2`` over the powers evaluated.
    at_power : int
        The ``k`` where it is reached.

    Raises
    ------
    InputError
        If ``t`` is not finite or its entries are too large to multiply safely.
    """
    t = np.asarray(t, dtype=float)
    check_finite_operator(t)
    n = t.shape[0]
    if transient_growth_method(n, max_power) == "every power":
        powers = list(range(1, max_power + 1))
    else:
        powers, k = list(range(1, min(16, max_power) + 1)), 16
        while k < max_power:
            d = max(1, k // 16)
            powers += [p for p in range(k + d, min(2 * k, max_power) + 1, d)]
            k *= 2
    best, best_k = 0.0, 0
    tk, k_now, step_cache = np.eye(n), 0, {}
    for i, k in enumerate(powers):
        d = k - k_now
        if d not in step_cache:
            step_cache[d] = np.linalg.matrix_power(t, d) if d > 1 else t
        tk, k_now = tk @ step_cache[d], k
        norm = _spectral_norm(tk)
        if progress is not None:
            progress(i + 1, len(powers))
        if norm > best:
            best, best_k = norm, k
        if norm < 1e-3 * best or not math.isfinite(norm):
            break
    return best, best_k


def jordan_evolution(t: np.ndarray, du1: np.ndarray, trials: int) -> np.ndarray:
    """``Delta u(k) = T^(k-1) Delta u(1)``, ``k = 1..trials``, by the binomial expansion.

    For a single-input reset operator ``T = lambda I + N``: exact up to rounding, with no
    repeated matrix powers (and no spurious growth of a defective ``T``).

    Parameters
    ----------
    t : ndarray, shape (M, M)
        Lower triangular with a constant diagonal ``lambda``.
    du1 : array_like, shape (M,)
        The first trial's input error ``Delta u(1)``.
    trials : int
        The number of trials ``K``.

    Returns
    -------
    ndarray, shape (K, M)
        Row ``k - 1`` is ``Delta u(k)``.

    Raises
    ------
    InputError
        If ``t`` is not lower triangular with a constant diagonal.
    """
    m = t.shape[0]
    lam = t[0, 0]
    if not (np.allclose(np.diag(t), lam) and np.allclose(np.triu(t, 1), 0)):
        raise InputError(
            "the binomial expansion needs a lower-triangular T with a constant diagonal"
        )
    n_mat = t - lam * np.eye(m)
    w = [np.asarray(du1, dtype=float)]
    for _ in range(1, m):
        w.append(n_mat @ w[-1])
    w = np.array(w)  # (m, m): w[r] = N^r du1
    out = np.empty((trials, m))
    ks = np.arange(trials)  # power k - 1
    for idx, kk in enumerate(ks):
        r = np.arange(min(kk, m - 1) + 1)
        if lam == 0:
            coeff = np.where(r == kk, 1.0, 0.0)
        else:
            logc = (
                gammaln(kk + 1)
                - gammaln(r + 1)
                - gammaln(kk - r + 1)
                + (kk - r) * math.log(abs(lam))
            )
            coeff = np.exp(logc) * np.sign(lam) ** (kk - r)
        out[idx] = coeff @ w[: r.size]
    return out


def scaled_norms(v: np.ndarray) -> np.ndarray:
    """Row-wise 2-norms that do not underflow for tiny entries (errors decay to 1e-300)."""
    v = np.atleast_2d(np.asarray(v, dtype=float))
    scale = np.max(np.abs(v), axis=1)
    safe = np.where(scale > 0, scale, 1.0)
    return np.linalg.norm(v / safe[:, None], axis=1) * scale


def per_sample_rates(du: np.ndarray, trials: np.ndarray | None = None) -> np.ndarray:
    """``|Delta u_i(k+1)| / |Delta u_i(k)|`` per trial and sample (nan where the error is zero).

    With ``trials`` (the trial numbers of the rows, e.g. a strided history) the ratio between
    stored rows is turned into a per-trial rate.
    """
    a = np.abs(np.asarray(du, dtype=float))
    gaps = np.ones(len(a) - 1) if trials is None else np.diff(np.asarray(trials, dtype=float))
    with np.errstate(divide="ignore", invalid="ignore"):
        r = (a[1:] / a[:-1]) ** (1.0 / gaps[:, None])
    r[~np.isfinite(r)] = np.nan
    return r


def stability_map(operator_for, kp_scales, kd_scales) -> np.ndarray:
    """Spectral radius of ``operator_for(kp_scale, kd_scale)`` over a grid (rows: ``kd``)."""
    out = np.empty((len(kd_scales), len(kp_scales)))
    for i, kd in enumerate(kd_scales):
        for j, kp in enumerate(kp_scales):
            out[i, j] = float(np.max(np.abs(scipy.linalg.eigvals(operator_for(kp, kd)))))
    return out


def top(values: np.ndarray, count: int = 10) -> list[list[float]]:
    """The ``count`` largest by modulus, as ``[re, im]`` pairs."""
    return [[float(np.real(v)), float(np.imag(v))] for v in values[:count]]
