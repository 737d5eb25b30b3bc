"""Trial-to-trial error operators of a law on an LTI plant (thesis chapters 4 and 5).

With ``Delta u = u* - u``, ``Delta x = x* - x`` and the lifted law ``u(k+1) = R u(k) + G e(k)``
(:mod:`ilc.learn.laws`), the errors of one trial are ``Delta X = Phi Delta x(1) + Gamma Delta u``,
``e = Cbar Delta X``, and the next inputs' errors are

    Delta u(k+1) = (R - G Cbar Gamma) Delta u(k) - G Cbar Phi Delta x(1, k).

* Reset (``Delta x(1) = 0``): ``T = R - G Cbar Gamma``; for D-ILC this is eq. 4.43.
* Cyclic (``Delta x(1, k+1) = Delta x(M+1, k)``): the augmented operator on
  ``[Delta x(1); Delta u]`` with first block row ``[A^M, A^(M-1) B, ..., B]`` (eq. 5.5 for
  D-ILC, 5.22 for PD-ILC; docs/conventions.md, thesis note 11).

These hold for the homogeneous part; the forgetting factor's anchor adds a constant term.
"""

from __future__ import annotations

import numpy as np

from ilc.errors import InputError
from ilc.learn.laws import UpdateLaw
from ilc.learn.plants import LTIPlant


def operator_memory_bytes(n: int, p: int, q: int, m: int, cyclic: bool = False) -> float:
    """Peak bytes to build and analyse an error operator for ``M = m`` samples.

    The lifted plant (``Phi``, ``Gamma``, ``Cbar``), the law (``R``, ``G``) and about ten
    operator-sized arrays for its products, eigendecomposition (complex) and SVD.
    """
    size = m * p + (n if cyclic else 0)
    lifted = (m + 1) * n * (n + m * p) + ((m + 1) * q) * ((m + 1) * n)
    law = (m * p) ** 2 + m * p * (m + 1) * q
    return 8.0 * (lifted + law + 10 * size**2)


def input_error_operator(
    plant: LTIPlant, law: UpdateLaw, m: int, cyclic: bool = False
) -> np.ndarray:
    """The trial-to-trial input-error operator ``T`` (reset) or ``T_aug`` (cyclic).

    Parameters
    ----------
    plant : LTIPlant
        The plant, with ``n`` states, ``p`` inputs and ``q`` outputs.
    law : UpdateLaw
        The update law.
    m : int
        Samples per trial ``M`` (at least 2).
    cyclic : bool, optional
        Reset (``Delta x(1) = 0``, the default) or cyclic (the error carries over).

    Returns
    -------
    ndarray
        Reset: ``T = R - G Cbar Gamma``, shape ``(M p, M p)``, on ``Delta u``. Cyclic:
        ``T_aug``, shape ``(n + M p, n + M p)``, on ``[Delta x(1); Delta u]``.

    Raises
    ------
    InputError
        If ``m`` is not an integer >= 2, or a gain does not fit the plant.
    """
    lift, lw = plant.lifted(m), law.lifted(plant, m)
    g_c = lw.gain @ lift.cbar
    t_uu = lw.retain - g_c @ lift.gamma
    if not cyclic:
        return t_uu
    n = plant.n
    top = np.hstack([lift.phi[-n:], lift.gamma[-n:]])
    return np.vstack([top, np.hstack([-g_c @ lift.phi, t_uu])])


def affine_term(
    plant: LTIPlant,
    law: UpdateLaw,
    m: int,
    u_star: np.ndarray,
    u_first: np.ndarray,
    cyclic: bool = False,
) -> np.ndarray:
    """Constant ``c`` in ``v(k+1) = T v(k) + c``: ``(I - R) u* - a u(1st trial)``.

    Zero for laws with ``R = I`` and no anchor; the Q-filter and the forgetting factor make
    the error recursion affine, so their errors settle at ``(I - T)^-1 c`` instead of zero.
    """
    lw = law.lifted(plant, m)
    u_star, u_first = np.ravel(u_star), np.ravel(u_first)
    c = (np.eye(len(lw.retain)) - lw.retain) @ u_star - lw.anchor * u_first
    return np.concatenate([np.zeros(plant.n), c]) if cyclic else c


def output_error_matrix(plant: LTIPlant, law: UpdateLaw, m: int) -> np.ndarray:
    """Reset output-error evolution ``e(k+1) = L_e e(k)`` on ``e(2..M+1)`` (eq. 4.20 for D-ILC).

    Under reset ``e(k) = Cbar Gamma Delta u(k)`` so ``L_e = I - Cbar Gamma G`` restricted to the
    samples the inputs reach (``e(1)`` is always zero). The thesis prints it for ``e(2..M)``.

    Parameters
    ----------
    plant : LTIPlant
        The plant, with ``q`` outputs.
    law : UpdateLaw
        A law of the form ``u(k+1) = u(k) + G e(k)`` (``R = I``, no anchor).
    m : int
        Samples per trial ``M`` (at least 2).

    Returns
    -------
    ndarray, shape (M q, M q)
        ``L_e`` on the stacked errors ``e(2..M+1)``.

    Raises
    ------
    InputError
        If the law also scales ``u(k)`` (``R != I`` or an anchor), or ``m`` is invalid.
    """
    lift, lw = plant.lifted(m), law.lifted(plant, m)
    q = plant.q
    h = (lift.cbar @ lift.gamma)[q:]  # e(2..M+1) from Delta u
    if lw.anchor or not np.allclose(lw.retain, np.eye(len(lw.retain))):
        raise InputError(
            f"the output-error matrix needs u(k+1) = u(k) + G e(k); {law.name} also scales u(k)"
        )
    return np.eye(h.shape[0]) - h @ lw.gain[:, q:]


def state_error_operator(
    plant: LTIPlant, law: UpdateLaw, m: int, cyclic: bool = False
) -> np.ndarray:
    """``Delta X(k+1) = L_x Delta X(k)`` on the stacked state errors ``x(1..M+1)``.

    Derived here (docs/conventions.md, thesis note 10: eqs. 5.19 and 5.33 are not used). The trial's
    errors determine the augmented error: ``Delta x(1)`` is the first block and, for ``B`` of
    full column rank, ``Delta u(i) = B^+ (Delta x(i+1) - A Delta x(i))``. Hence
    ``L_x = S T P`` with ``S = [Phi, Gamma]`` (or ``Gamma`` under reset), ``T`` the operator
    above and ``P`` that recovery map.

    Parameters
    ----------
    plant : LTIPlant
        The plant, with ``n`` states and ``p`` inputs; ``B`` of full column rank.
    law : UpdateLaw
        The update law.
    m : int
        Samples per trial ``M`` (at least 2).
    cyclic : bool, optional
        Reset (the default) or cyclic, as in :func:`input_error_operator`.

    Returns
    -------
    ndarray, shape ((M + 1) n, (M + 1) n)
        ``L_x`` on the stacked state errors ``Delta x(1..M+1)``.

    Raises
    ------
    InputError
        If ``B`` is not of full column rank, or ``m`` or a gain is invalid.
    """
    n, p = plant.n, plant.p
    if np.linalg.matrix_rank(plant.B) < p:
        raise InputError("the state-error operator needs B of full column rank")
    lift = plant.lifted(m)
    b_pinv = np.linalg.pinv(plant.B)
    rec_u = np.zeros((m * p, (m + 1) * n))
    for i in range(m):
        rec_u[i * p : (i + 1) * p, (i + 1) * n : (i + 2) * n] = b_pinv
        rec_u[i * p : (i + 1) * p, i * n : (i + 1) * n] = -b_pinv @ plant.A
    t = input_error_operator(plant, law, m, cyclic)
    if not cyclic:
        return lift.gamma @ t @ rec_u
    rec_x = np.zeros((n, (m + 1) * n))
    rec_x[:, :n] = np.eye(n)
    return np.hstack([lift.phi, lift.gamma]) @ t @ np.vstack([rec_x, rec_u])


def theorem_5_1_eigenvector(plant: LTIPlant, m: int) -> np.ndarray:
    """Eq. 5.15: ``[(I - A)^-1 B, 1, ..., 1] v_u1`` (single input).

    Unit 2-norm, input entries > 0.
    """
    if plant.p != 1:
        raise InputError("the eq. 5.15 construction is for a single input")
    v = np.concatenate([np.linalg.solve(np.eye(plant.n) - plant.A, plant.B).ravel(), np.ones(m)])
    return v / np.linalg.norm(v)
