"""Hand-written numpy compass-gait dynamics: the code a user would otherwise write.

It transcribes the thesis equations directly (with ``l = a + b``): ``M`` of eq. 3.12, the
Coriolis term ``C(q, dq) dq`` of eq. 3.14 (a valid factorisation, docs/conventions.md,
thesis note 2) and ``G`` of eq. 3.28 for a slope ``gamma``. It serves two purposes: the
speed baseline of ``ilc bench`` and an independent check of the generated code in the
tests. Every function is vectorised: ``x`` may be ``(4,)`` or ``(N, 4)``.
"""

from __future__ import annotations

import numpy as np

THESIS_PARAMS = {"m": 5.0, "m_h": 10.0, "a": 0.5, "b": 0.5, "g": 9.81, "slope": 0.0}


def mass_matrix(q, m, m_h, a, b, **_):
    """Eq. 3.12."""
    q = np.asarray(q, dtype=float)
    l, c2 = a + b, np.cos(q[..., 1])  # noqa: E741 (the leg length, as in the thesis)
    m11 = m_h * l**2 + m * (l**2 + a**2 + b**2 - 2 * b * l * c2)
    m12 = m * (b**2 - b * l * c2)
    m22 = np.full_like(c2, m * b**2)
    return np.stack([np.stack([m11, m12], -1), np.stack([m12, m22], -1)], -2)


def coriolis_matrix_thesis(q, dq, m, a, b, **_):
    """Eq. 3.14 exactly as printed (not the Christoffel matrix, but ``C dq`` is right)."""
    q, dq = np.asarray(q, dtype=float), np.asarray(dq, dtype=float)
    k = m * b * (a + b) * np.sin(q[..., 1])
    z = np.zeros_like(k)
    return np.stack(
        [np.stack([2 * k * dq[..., 1], k * dq[..., 1]], -1), np.stack([-k * dq[..., 0], z], -1)], -2
    )


def gravity(q, m, m_h, a, b, g, slope=0.0, **_):
    """Eq. 3.28 (eq. 3.15 when ``slope = 0``)."""
    q = np.asarray(q, dtype=float)
    l = a + b  # noqa: E741
    s1, s12 = np.sin(q[..., 0] + slope), np.sin(q[..., 0] + q[..., 1] + slope)
    return np.stack([-(m * (a + l) + m_h * l) * g * s1 + m * g * b * s12, m * g * b * s12], -1)


def dynamics(x, u, m, m_h, a, b, g, slope=0.0, **_):
    """``dx`` of eq. 3.18, with the 2x2 solve written out (vectorised over leading axes)."""
    x, u = np.asarray(x, dtype=float), np.asarray(u, dtype=float)
    q1, q2, dq1, dq2 = x[..., 0], x[..., 1], x[..., 2], x[..., 3]
    l = a + b  # noqa: E741
    c2, s2 = np.cos(q2), np.sin(q2)
    m11 = m_h * l**2 + m * (l**2 + a**2 + b**2 - 2 * b * l * c2)
    m12 = m * (b**2 - b * l * c2)
    m22 = m * b**2
    k = m * b * l * s2
    s1, s12 = np.sin(q1 + slope), np.sin(q1 + q2 + slope)
    r1 = (
        u[..., 0]
        - k * (2 * dq1 * dq2 + dq2**2)
        + (m * (a + l) + m_h * l) * g * s1
        - m * g * b * s12
    )
    r2 = u[..., 1] + k * dq1**2 - m * g * b * s12
    det = m11 * m22 - m12 * m12
    return np.stack([dq1, dq2, (m22 * r1 - m12 * r2) / det, (m11 * r2 - m12 * r1) / det], -1)


def rk4_step(x, u, h, params):
    """One classical Runge-Kutta step of :func:`dynamics` (the per-step Python baseline)."""
    k1 = dynamics(x, u, **params)
    k2 = dynamics(x + h / 2 * k1, u, **params)
    k3 = dynamics(x + h / 2 * k2, u, **params)
    k4 = dynamics(x + h * k3, u, **params)
    return x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)


def reset_matrix_a19(q2, m, m_h):
    """Reset matrix of eq. A.19 (unit legs, ``a = b = 1/2``) at the pre-impact inter-leg angle."""
    c, c2 = np.cos(q2), np.cos(2 * q2)
    return np.array(
        [[-m + 2 * (m + 2 * m_h) * c, -m], [4 * (m + m_h) * (c2 - c), m * (1 - 2 * c)]]
    ) / (4 * m_h + 3 * m - 2 * m * c2)


def solve_ivp_step(x0, slope=0.0, method="RK45", rtol=1e-10, atol=1e-10, params=None):
    """One passive step as a user would write it: ``solve_ivp`` on :func:`dynamics` with a
    terminal heel-strike event (swing foot ahead, unit legs), then eqs. 3.20 and A.19."""
    import math

    from scipy.integrate import solve_ivp

    p = dict(THESIS_PARAMS, slope=slope, **(params or {}))

    def rhs(t, x):
        return dynamics(x, np.zeros(2), **p)

    def strike(t, x):
        foot_x = -math.sin(x[0]) + math.sin(x[0] + x[1])
        return math.cos(x[0]) - math.cos(x[0] + x[1]) if foot_x > 1e-3 else 1.0

    strike.terminal, strike.direction = True, -1
    sol = solve_ivp(
        rhs,
        (0.0, 3.0),
        np.asarray(x0, dtype=float),
        method=method,
        rtol=rtol,
        atol=atol,
        events=strike,
    )
    if not sol.t_events[0].size:
        raise RuntimeError("solve_ivp baseline: no heel strike within 3 s")
    xm = sol.y_events[0][0]
    x_post = np.concatenate([-xm[:2], reset_matrix_a19(xm[1], p["m"], p["m_h"]) @ xm[2:]])
    return x_post, float(sol.t_events[0][0])


def solve_ivp_zoh_step(
    x0, u_samples, ts, rtol=1e-10, atol=1e-10, params=None, missing_sample=False
):
    """One step under ZOH torque samples, the ``solve_ivp`` way: one integration per sample,
    a terminal heel-strike event, then eq. A.19. Returns ``(x_post, sample_states)``: the states
    at the sample instants before the impact, plus (``missing_sample=True``) the one after it,
    computed by integrating the struck sample on without the event."""
    import math

    from scipy.integrate import solve_ivp

    p = dict(THESIS_PARAMS, **(params or {}))

    def strike(t, x):
        foot_x = -math.sin(x[0]) + math.sin(x[0] + x[1])
        return math.cos(x[0]) - math.cos(x[0] + x[1]) if foot_x > 1e-3 else 1.0

    strike.terminal, strike.direction = True, -1
    x, samples = np.asarray(x0, dtype=float), [np.asarray(x0, dtype=float)]
    for k in range(40):
        u = np.asarray(u_samples[min(k, len(u_samples) - 1)], dtype=float)

        def rhs(t, z, u=u):
            return dynamics(z, u, **p)

        sol = solve_ivp(
            rhs,
            (0.0, ts),
            x,
            method="RK45",
            rtol=rtol,
            atol=atol,
            events=strike,
        )
        if sol.t_events[0].size:
            xm = sol.y_events[0][0]
            if missing_sample:
                on = solve_ivp(
                    rhs,
                    (0.0, ts),
                    x,
                    method="RK45",
                    rtol=rtol,
                    atol=atol,
                )
                samples.append(on.y[:, -1])
            return np.concatenate(
                [-xm[:2], reset_matrix_a19(xm[1], p["m"], p["m_h"]) @ xm[2:]]
            ), np.array(samples)
        x = sol.y[:, -1]
        samples.append(x)
    raise RuntimeError("solve_ivp baseline: no heel strike within 40 samples")
